//! Goal poses and their features for clustering.

use nalgebra::{Matrix4, UnitQuaternion, Vector3};

/// A pose: position (m) and orientation (`world_from_tool`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalPose {
    /// x y z (m).
    pub position: [f64; 3],
    /// Orientation.
    pub orientation: UnitQuaternion<f64>,
}

impl GoalPose {
    /// The orientation as `[w, x, y, z]` with `w ≥ 0` (a fixed sign for output).
    pub fn wxyz(&self) -> [f64; 4] {
        let q = self.orientation.quaternion();
        let s = if q.w < 0.0 { -1.0 } else { 1.0 };
        [s * q.w, s * q.i, s * q.j, s * q.k]
    }
}

/// The average rotation of `rotations`: the unit eigenvector of the largest eigenvalue of
/// `Σ q qᵀ` (Markley et al. 2007), which ignores the sign ambiguity of quaternions and never
/// touches Euler angles. `None` for an empty slice.
///
/// ```
/// use manigraph::skills::mean_orientation;
/// use nalgebra::{UnitQuaternion, Vector3};
/// let a = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 3.1);
/// let b = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -3.1); // 0.08 rad from a
/// let mean = mean_orientation(&[a, b]).unwrap();
/// assert!(mean.angle_to(&UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)) < 1e-9);
/// ```
pub fn mean_orientation(rotations: &[UnitQuaternion<f64>]) -> Option<UnitQuaternion<f64>> {
    if rotations.is_empty() {
        return None;
    }
    let mut m = Matrix4::zeros();
    for q in rotations {
        let v = q.quaternion().coords;
        m += v * v.transpose();
    }
    let eigen = m.symmetric_eigen();
    let best = (0..4).max_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]))?;
    let v = eigen.eigenvectors.column(best);
    // coords are (i, j, k, w).
    Some(UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        v[3], v[0], v[1], v[2],
    )))
}

/// Clustering features of a goal: position (m), then the rotation vector from `reference`
/// (rad) times `metres_per_radian`.
pub(crate) fn pose_features(
    goal: &GoalPose,
    reference: &UnitQuaternion<f64>,
    metres_per_radian: f64,
) -> [f64; 6] {
    let r: Vector3<f64> = (reference.inverse() * goal.orientation).scaled_axis();
    let p = goal.position;
    [
        p[0],
        p[1],
        p[2],
        r.x * metres_per_radian,
        r.y * metres_per_radian,
        r.z * metres_per_radian,
    ]
}
