//! Orientation as a continuous quantity: rotation vectors relative to a reference.
//!
//! Raw roll-pitch-yaw angles wrap at ±π and lose a degree of freedom near pitch ±π/2
//! (gimbal lock), where roll and yaw swing wildly while the tool barely turns. Angles are
//! therefore converted to a rotation once, and every later computation uses rotations.

use nalgebra::{Quaternion, UnitQuaternion};

/// The rotation of fixed-axis roll-pitch-yaw angles, `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
pub fn from_fixed_rpy(roll: f64, pitch: f64, yaw: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(roll, pitch, yaw)
}

/// A unit quaternion from `w x y z` components (normalised).
pub fn from_wxyz(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// The rotation vector (axis × angle, rad) of `reference⁻¹ · q`: continuous in `q` while
/// the relative angle stays below π.
///
/// ```
/// use manigraph::signals::orientation::{from_fixed_rpy, rotation_vector_from};
/// // Near gimbal lock, a tiny tool rotation is a tiny rotation vector even though roll
/// // and yaw jump by nearly π.
/// let a = from_fixed_rpy(0.1, -1.5707, 0.2);
/// let b = from_fixed_rpy(0.1 + 2.7, -1.5707, 0.2 - 2.7);
/// let v = rotation_vector_from(&a, &b);
/// assert!(v.iter().map(|x| x * x).sum::<f64>().sqrt() < 1e-3);
/// ```
pub fn rotation_vector_from(reference: &UnitQuaternion<f64>, q: &UnitQuaternion<f64>) -> [f64; 3] {
    let v = (reference.inverse() * q).scaled_axis();
    [v.x, v.y, v.z]
}
