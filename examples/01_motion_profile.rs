//! Example 1: the jerk-limited motion profile of the seed case (108 m, 6 m/s, 1 m/s², jerk 0.5 m/s³).
//!
//! Run with `cargo run --release --example 01_motion_profile`. Prints the seven phases of the
//! profile and the commanded kinematics at a few instants. The seed paper's trip takes 26 s: two
//! jerk phases of a/j = 2 s bracket each 4 s constant-acceleration phase, and the car cruises for 10 s.

use hoistopt::motion::Profile;
use hoistopt::problem::Problem;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The problem file is validated exactly as `hoistopt check` does; units are SI throughout.
    let problem = Problem::from_toml_str(include_str!("../problems/seed-108m.toml"))?;
    let baseline = problem
        .baseline
        .as_ref()
        .ok_or("the seed file has a [baseline]")?;

    // A profile needs the travel [m], the speed [m/s], the acceleration [m/s²] and the corner jerks.
    let profile = Profile::new(
        problem.hoistway.travel,
        problem.drive.speed,
        problem.drive.acceleration,
        baseline.jerks,
    )?;
    println!(
        "travel {} m, peak velocity {:.3} m/s, peak acceleration {:.3} m/s^2, flight time {:.3} s",
        profile.travel(),
        profile.peak_velocity(),
        profile.peak_acceleration(),
        profile.flight_time()
    );

    // The seven phases: jerk, constant acceleration, jerk, cruise, jerk, constant deceleration, jerk.
    println!("phase  start [s]  duration [s]  jerk [m/s^3]");
    for (i, p) in profile.phases().iter().enumerate() {
        println!(
            "{i:>5}  {:>9.3}  {:>12.3}  {:>12.3}",
            p.start, p.duration, p.jerk
        );
    }

    // The commanded state along the travel at a few instants.
    println!("t [s]   s [m]    v [m/s]  a [m/s^2]  j [m/s^3]");
    for t in [
        0.0,
        1.0,
        2.0,
        4.0,
        8.0,
        13.0,
        20.0,
        25.0,
        profile.flight_time(),
    ] {
        let k = profile.state(t);
        println!(
            "{t:>5.1}  {:>7.3}  {:>7.3}  {:>9.3}  {:>9.3}",
            k.s, k.v, k.a, k.j
        );
    }
    Ok(())
}
