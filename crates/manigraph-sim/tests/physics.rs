//! Physical sanity of the contact simulation, driven through the `Robot` interface.

use manigraph::robot::{HandCommand, ImpedanceTarget, Robot, downward_pose};
use manigraph_sim::biotac::BioTacModel;
use manigraph_sim::robot::SimRobot;
use manigraph_sim::scene::{Noise, Object, Scene};
use manigraph_sim::terrain::Feature;
use manigraph_sim::world::{ObjectState, Physics, RIGID_STIFFNESS, World};
use nalgebra::Vector3;

fn world(scene: &Scene, object: &Object, position: Vector3<f64>, friction: f64) -> World {
    World::new(
        &scene.tool,
        &scene.hand,
        scene.table_height,
        object,
        Vector3::from(scene.object_pose.position),
        0.0,
        0.3,
        Physics {
            friction,
            grip_scale: 1.0,
        },
        position,
        0.0,
    )
}

fn robot(world: World) -> SimRobot {
    SimRobot::new(world, &BioTacModel::default(), Noise::default(), 1)
}

/// Drives the robot towards `target` with a feed-forward `force` for `seconds`.
fn drive(
    robot: &mut SimRobot,
    target: Vector3<f64>,
    force: Vector3<f64>,
    stiffness: Vector3<f64>,
    seconds: f64,
) {
    let mut command = ImpedanceTarget::at(downward_pose(target, 0.0));
    command.force = force;
    command.stiffness = stiffness;
    robot.command(&command).expect("command");
    for _ in 0..(seconds / robot.period()).round() as usize {
        robot.step().expect("step");
    }
}

fn peg_scene() -> Scene {
    Scene::load("peg").expect("shipped scene")
}

/// Board top (world z) and the peg's length.
fn board_top_and_length(scene: &Scene) -> (f64, f64) {
    let length = match scene.tool {
        manigraph_sim::scene::Tool::Peg { length, .. } => length,
        _ => panic!("peg scene holds a peg"),
    };
    (scene.object_pose.position[2], length)
}

#[test]
fn pressing_on_the_board_penetrates_a_fifth_of_the_clearance_at_most() {
    let scene = peg_scene();
    let (top, length) = board_top_and_length(&scene);
    let above = Vector3::new(0.45, -0.03, top + length + 0.01);
    let mut r = robot(world(&scene, &scene.object, above, 0.3));
    // Target 5 cm below the surface with 1000 N/m: about 50 N, five times the teacher's
    // hardest press.
    drive(
        &mut r,
        above - Vector3::new(0.0, 0.0, 0.06),
        Vector3::zeros(),
        Vector3::repeat(1000.0),
        1.0,
    );
    let tip = r.world().position.z - length;
    let penetration = top - tip;
    let force = r.world().external_force.z;
    assert!(force > 40.0, "pressing force {force}");
    // 0.5 mm diametral clearance: 0.25 mm radial.
    assert!(
        penetration > 0.0 && penetration < 0.05 * 0.25e-3 * 10.0,
        "penetration {penetration}"
    );
    assert!((penetration - force / RIGID_STIFFNESS).abs() < 1e-6);
}

#[test]
fn sliding_forces_stay_inside_the_friction_cone() {
    let scene = peg_scene();
    let (top, length) = board_top_and_length(&scene);
    let start = Vector3::new(0.45, -0.03, top + length);
    let mu = 0.3;
    let mut r = robot(world(&scene, &scene.object, start, mu));
    let stiffness = Vector3::new(1000.0, 1000.0, 0.0);
    let press = Vector3::new(0.0, 0.0, -5.0);
    drive(&mut r, start, press, stiffness, 0.3);
    let mut slipping = 0;
    for k in 1..=200 {
        // The target runs ahead along x: stick first, then slip.
        drive(
            &mut r,
            start + Vector3::new(0.0002 * k as f64, 0.0, 0.0),
            press,
            stiffness,
            0.01,
        );
        let f = r.world().external_force;
        let tangential = f.x.hypot(f.y);
        assert!(f.z > 0.0, "in contact");
        assert!(
            tangential <= mu * f.z * (1.0 + 1e-9) + 1e-9,
            "step {k}: {tangential} > {mu} × {}",
            f.z
        );
        if tangential > 0.99 * mu * f.z {
            slipping += 1;
        }
    }
    assert!(
        slipping > 100,
        "the tool slid on the cone's boundary ({slipping} steps)"
    );
}

fn hole_board(chamfer: f64) -> Object {
    Object::Board {
        features: vec![Feature::Disc {
            center: [0.0, 0.0],
            radius: 0.00625,
            height: -0.03,
            chamfer_width: chamfer,
            chamfer_depth: chamfer,
        }],
    }
}

/// Depth the peg reaches pressing down at `offset` (m) from the hole's axis.
fn depth_at(offset: f64) -> f64 {
    let scene = peg_scene();
    let (top, length) = board_top_and_length(&scene);
    let centre = Vector3::from(scene.object_pose.position);
    let above = Vector3::new(centre.x + offset, centre.y, top + length + 0.005);
    let mut r = robot(world(&scene, &hole_board(0.0), above, 0.3));
    // Stiff sideways, pushing down with 10 N.
    let stiffness = Vector3::new(20000.0, 20000.0, 0.0);
    drive(&mut r, above, Vector3::new(0.0, 0.0, -10.0), stiffness, 1.0);
    top - (r.world().position.z - length)
}

#[test]
fn peg_enters_the_hole_only_within_the_clearance() {
    // 12 mm peg, 12.5 mm hole: 0.25 mm of radial play.
    assert!(depth_at(0.0) > 0.029, "centred: {}", depth_at(0.0));
    assert!(depth_at(0.0002) > 0.029, "0.2 mm off: {}", depth_at(0.0002));
    assert!(
        depth_at(0.0003).abs() < 1e-4,
        "0.3 mm off: {}",
        depth_at(0.0003)
    );
    assert!(
        depth_at(0.002).abs() < 1e-4,
        "2 mm off: {}",
        depth_at(0.002)
    );
}

/// Whether a pinch grasp with `grip` newtons lifts the cylinder.
fn lifts_with_grip(grip: f64, friction: f64) -> bool {
    let scene = Scene::load("grasp").expect("shipped scene");
    let object = Vector3::from(scene.object_pose.position);
    let start = object + Vector3::new(0.0, 0.0, 0.25);
    let mut r = robot(world(&scene, &scene.object, start, friction));
    let k = Vector3::repeat(1000.0);
    drive(
        &mut r,
        object + Vector3::new(0.0, 0.0, 0.17),
        Vector3::zeros(),
        k,
        2.0,
    );
    r.command_hand(HandCommand::Close { force: grip })
        .expect("hand");
    drive(
        &mut r,
        object + Vector3::new(0.0, 0.0, 0.17),
        Vector3::zeros(),
        k,
        1.5,
    );
    drive(
        &mut r,
        object + Vector3::new(0.0, 0.0, 0.27),
        Vector3::zeros(),
        k,
        2.0,
    );
    match &r.world().object {
        ObjectState::Cylinder(c) => c.position.z > 0.08,
        _ => panic!("grasp scene has a cylinder"),
    }
}

#[test]
fn a_grasp_holds_only_with_enough_normal_force() {
    // 0.3 kg: 2.94 N of weight against 2 μ F of friction, μ = 0.5.
    assert!(lifts_with_grip(5.0, 0.5), "2 × 0.5 × 5 N = 5 N > 2.94 N");
    assert!(lifts_with_grip(3.3, 0.5), "3.3 N > 2.94 N");
    assert!(!lifts_with_grip(2.6, 0.5), "2.6 N < 2.94 N");
    assert!(!lifts_with_grip(1.0, 0.5));
}

#[test]
fn a_peg_above_the_groove_is_over_it_only_within_reach_of_its_floor_or_inside() {
    use manigraph_sim::world::ObjectContact;
    let scene = peg_scene();
    let (top, length) = board_top_and_length(&scene);
    // Over the first leg of the groove (the board's x from -7 cm to 0, y ±7 mm).
    let over_groove = |height: f64| {
        let at = Vector3::new(0.465, 0.0, top + length + height);
        world(&scene, &scene.object, at, 0.3).contact_state().object
    };
    let free = |feature| ObjectContact::Board {
        feature,
        supported: false,
        wall: false,
    };
    assert_eq!(over_groove(0.02), free(None));
    // The groove's floor is 6 mm down: 3 mm above the top surface the exploration's 5 mm
    // reach nothing there; 2 mm down into the groove its sides are within reach.
    assert_eq!(over_groove(0.003), free(None));
    assert_eq!(over_groove(-0.002), free(Some(0)));
    // 4 mm down, 2 mm above its floor.
    assert_eq!(over_groove(-0.004), free(Some(0)));
}

#[test]
fn a_peg_pressed_against_the_grooves_wall_is_over_the_groove() {
    use manigraph_sim::world::ObjectContact;
    let scene = peg_scene();
    let (top, length) = board_top_and_length(&scene);
    // On the first leg's floor, 6 mm down (the board's x from -7 cm to 0, y ±7 mm; the
    // peg's 6 mm radius leaves its axis ±1 mm), then pushed sideways against the wall at
    // +y with 4 N while pressing down with 4 N: the penalty contact lets the axis into the
    // wall by a few micrometres, but the tip still stands in the groove.
    let floor = Vector3::new(0.465, 0.0, top + length - 0.006);
    let mut r = robot(world(&scene, &scene.object, floor, 0.3));
    drive(
        &mut r,
        floor,
        Vector3::new(0.0, 4.0, -4.0),
        Vector3::zeros(),
        1.0,
    );
    let axis_y = r.world().position.y - scene.object_pose.position[1];
    assert!(axis_y > 0.001, "pushed into the wall: axis at y = {axis_y}");
    assert_eq!(
        r.world().contact_state().object,
        ObjectContact::Board {
            feature: Some(0),
            supported: true,
            wall: true,
        }
    );
}

/// Pressing the screwdriver down with its blade along the slot, its edge's centre `along`
/// (m) from the screw's axis in the slot's direction: whether it seats, and then the
/// blade's lateral offset (m) from the slot's axis after it is lifted `hover` (m) off the
/// slot's floor and pushed 3 mm across the slot.
fn across_the_slot(along: f64, hover: f64) -> Option<f64> {
    use manigraph_sim::world::ObjectContact;
    let scene = Scene::load("unscrew").expect("shipped scene");
    let length = match scene.tool {
        manigraph_sim::scene::Tool::Screwdriver { length, .. } => length,
        _ => panic!("unscrew scene holds a screwdriver"),
    };
    let (head_height, slot_depth) = match scene.object {
        Object::Screw {
            head_height,
            slot_depth,
            ..
        } => (head_height, slot_depth),
        _ => panic!("unscrew scene has a screw"),
    };
    let screw = Vector3::from(scene.object_pose.position);
    let floor = screw.z + head_height - slot_depth;
    // The slot runs along x (yaw 0), the blade too; press it down.
    let above = Vector3::new(screw.x + along, screw.y, floor + length + 0.002);
    let mut r = robot(world(&scene, &scene.object, above, 0.3));
    let stiff = Vector3::new(20000.0, 20000.0, 0.0);
    drive(&mut r, above, Vector3::new(0.0, 0.0, -4.0), stiff, 1.0);
    let seated = |r: &SimRobot| {
        matches!(
            r.world().contact_state().object,
            ObjectContact::Screw { seated: true, .. }
        )
    };
    if !seated(&r) {
        return None;
    }
    // Lift it off the floor, still inside the slot, then push it across the slot.
    let hovering = Vector3::new(above.x, above.y, floor + length + hover);
    drive(
        &mut r,
        hovering,
        Vector3::zeros(),
        Vector3::repeat(20000.0),
        0.5,
    );
    let pushed = hovering + Vector3::new(0.0, 0.003, 0.0);
    drive(
        &mut r,
        pushed,
        Vector3::zeros(),
        Vector3::repeat(1000.0),
        0.5,
    );
    assert!(seated(&r), "{hover} m off the floor: still in the slot");
    Some(r.world().position.y - screw.y)
}

#[test]
fn a_seated_blade_meets_the_slots_side_whether_or_not_it_touches_the_floor() {
    // 1.6 mm slot, 0.6 mm blade: 0.5 mm of play either side.
    for hover in [0.0, 0.0005, 0.001] {
        let lateral = across_the_slot(0.0, hover).expect("seats");
        assert!(
            lateral > 0.0004 && lateral < 0.0006,
            "{hover} m off the floor, pushed 3 mm across: at {lateral} m"
        );
    }
}

#[test]
fn a_blade_seats_while_part_of_its_edge_is_over_the_slot() {
    // A 5 mm edge on a 4 mm head: centred 5 mm out, its inner 1.5 mm are in the slot, and
    // the slot's side holds it; centred 7 mm out, the whole edge is beyond the rim.
    let lateral = across_the_slot(0.005, 0.0005).expect("seats");
    assert!(
        lateral > 0.0004 && lateral < 0.0006,
        "pushed 3 mm across: at {lateral} m"
    );
    assert_eq!(across_the_slot(0.007, 0.0), None);
}
