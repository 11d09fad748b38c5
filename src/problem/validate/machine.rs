//! `[machine]` and `[emergency_stop]`: the coupled drive's keys and the emergency stop's, each
//! failure an error naming key, value with unit and rule.

use super::*;

/// `[machine]` and `[emergency_stop]`. A `[machine]` table with `inertia` alone gives the sheave
/// inertia of the emergency stops; the trips keep the rigid sheave at ideal speed control (no
/// coupled drive).
pub(super) fn validate_machine_and_stop(
    e: &mut Errs,
    raw: &RawProblem,
    travel: Option<f64>,
) -> (Option<Machine>, Option<EmergencyStop>) {
    let has_counterweight = raw.counterweight.is_some();
    let inertia_only = raw.machine.as_ref().is_some_and(|m| {
        m.speed_loop.is_none()
            && m.speed_loop_damping.is_none()
            && m.eccentricity.is_none()
            && m.eccentricity_phase.is_none()
            && m.rated_torque.is_none()
            && m.ripple.is_empty()
    });
    let machine = raw
        .machine
        .as_ref()
        .filter(|_| !inertia_only)
        .and_then(|m| validate_machine(e, m, has_counterweight));
    let sheave_inertia = raw.machine.as_ref().and_then(|m| m.inertia);
    if inertia_only {
        match sheave_inertia {
            Some(j) => {
                e.positive("machine.inertia", j, "kg m^2");
            }
            None => e.push("machine.inertia", "missing: required in [machine] [kg m^2]"),
        }
    }
    let emergency_stop = raw.emergency_stop.as_ref().and_then(|es| {
        validate_emergency_stop(e, es, has_counterweight, raw.machine.is_some(), travel).map(|s| {
            EmergencyStop {
                sheave_inertia: sheave_inertia.unwrap_or_default(),
                ..s
            }
        })
    });
    (machine, emergency_stop)
}

/// Most `[[machine.ripple]]` harmonics accepted [-].
pub const MAX_RIPPLE_HARMONICS: usize = 32;

/// Default speed-loop damping ratio `zeta_b` [-] (a well-damped PI loop).
pub const DEFAULT_SPEED_LOOP_DAMPING: f64 = 0.7;

/// `[emergency_stop]`: every key checked (key, value with unit, rule); the stop needs the
/// counterweight side and the sheave inertia `machine.inertia` (docs/model.md §11.2).
fn validate_emergency_stop(
    e: &mut Errs,
    es: &RawEmergencyStop,
    has_counterweight: bool,
    has_machine: bool,
    travel: Option<f64>,
) -> Option<EmergencyStop> {
    let before = e.0.len();
    if !has_counterweight {
        e.push(
            "emergency_stop",
            "given without a counterweight: the stop is simulated on the coupled two-span model; add a [counterweight] table",
        );
    }
    if !has_machine {
        e.push(
            "machine.inertia",
            "missing: an emergency stop needs the sheave inertia; add a [machine] table [kg m^2]",
        );
    }
    if let Some(t) = e.req("emergency_stop.brake_torque", &es.brake_torque, "N m") {
        e.positive("emergency_stop.brake_torque", t, "N m");
    }
    let brake_delay = es.brake_delay.unwrap_or(DEFAULT_BRAKE_DELAY_S);
    e.non_negative("emergency_stop.brake_delay", brake_delay, "s");
    let brake_rise = es.brake_rise.unwrap_or(DEFAULT_BRAKE_RISE_S);
    e.non_negative("emergency_stop.brake_rise", brake_rise, "s");
    if let Some(p) = &es.positions {
        if p.is_empty() || p.len() > MAX_STOP_LIST {
            e.push(
                "emergency_stop.positions",
                format!(
                    "{} m: must list 1 to {MAX_STOP_LIST} positions",
                    fmt_list(p)
                ),
            );
        }
        for (i, &z) in p.iter().enumerate() {
            let key = format!("emergency_stop.positions[{i}]");
            if e.finite(&key, z, "m") {
                if let Some(h) = travel.filter(|h| h.is_finite()) {
                    if !(z > 0.0 && z < h) {
                        e.push(
                            key,
                            format!(
                                "{} m: must lie strictly between the bottom landing (0 m) and the top landing ({} m)",
                                fmt_num(z),
                                fmt_num(h)
                            ),
                        );
                    }
                }
            }
        }
    }
    let load_fractions = es
        .load_fractions
        .clone()
        .unwrap_or_else(|| DEFAULT_STOP_LOAD_FRACTIONS.to_vec());
    if load_fractions.is_empty() || load_fractions.len() > MAX_STOP_LIST {
        e.push(
            "emergency_stop.load_fractions",
            format!(
                "{}: must list 1 to {MAX_STOP_LIST} load fractions",
                fmt_list(&load_fractions)
            ),
        );
    }
    for (i, &f) in load_fractions.iter().enumerate() {
        let key = format!("emergency_stop.load_fractions[{i}]");
        if e.finite(&key, f, "") && !(0.0..=MAX_LOAD_FRACTION).contains(&f) {
            e.push(
                key,
                format!(
                    "{}: must be between 0 and {MAX_LOAD_FRACTION} (EN 81-20 tests with 125 % of rated load)",
                    fmt_num(f)
                ),
            );
        }
    }
    (e.0.len() == before).then(|| EmergencyStop {
        brake_torque: es.brake_torque.unwrap_or_default(),
        brake_delay,
        brake_rise,
        positions: es.positions.clone(),
        load_fractions,
        sheave_inertia: 0.0,
    })
}

/// `[machine]`: every key checked (key, value with unit, rule).
fn validate_machine(e: &mut Errs, m: &RawMachine, has_counterweight: bool) -> Option<Machine> {
    let before = e.0.len();
    if !has_counterweight {
        e.push(
            "machine",
            "the coupled drive needs the counterweight side: add a [counterweight] table",
        );
    }
    let inertia = e.req("machine.inertia", &m.inertia, "kg m^2");
    if let Some(j) = inertia {
        e.positive("machine.inertia", j, "kg m^2");
    }
    let f_b = e.req("machine.speed_loop", &m.speed_loop, "Hz");
    if let Some(f) = f_b {
        e.positive("machine.speed_loop", f, "Hz");
    }
    let zeta = m.speed_loop_damping.unwrap_or(DEFAULT_SPEED_LOOP_DAMPING);
    e.non_negative("machine.speed_loop_damping", zeta, "");
    let ecc = m.eccentricity.unwrap_or(0.0);
    e.non_negative("machine.eccentricity", ecc, "m");
    let phase = m.eccentricity_phase.unwrap_or(0.0);
    e.finite("machine.eccentricity_phase", phase, "deg");
    let rated = m.rated_torque.unwrap_or(0.0);
    if let Some(t) = m.rated_torque {
        e.positive("machine.rated_torque", t, "N m");
    } else if !m.ripple.is_empty() {
        e.push(
            "machine.rated_torque",
            "missing: required when [[machine.ripple]] is given [N m]",
        );
    }
    if m.ripple.len() > MAX_RIPPLE_HARMONICS {
        e.push(
            "machine.ripple",
            format!(
                "{} harmonics: give at most {MAX_RIPPLE_HARMONICS} (each order once)",
                m.ripple.len()
            ),
        );
    }
    let mut ripple = Vec::new();
    let mut orders: HashMap<u64, usize> = HashMap::new();
    for (i, r) in m.ripple.iter().enumerate() {
        let key = |k: &str| format!("machine.ripple[{i}].{k}");
        let order = e.req(&key("order"), &r.order, "");
        if let Some(o) = order {
            if e.positive(&key("order"), o, "per revolution") {
                if let Some(j) = orders.get(&o.to_bits()) {
                    e.push(
                        key("order"),
                        format!(
                            "{}: the same harmonic as machine.ripple[{j}] (one order listed twice): give each order once, with the amplitude and phase of their sum",
                            fmt_num(o)
                        ),
                    );
                } else {
                    orders.insert(o.to_bits(), i);
                }
            }
        }
        let amp = e.req(&key("amplitude"), &r.amplitude, "");
        if let Some(a) = amp {
            e.non_negative(&key("amplitude"), a, "of rated torque");
        }
        let ph = r.phase.unwrap_or(0.0);
        e.finite(&key("phase"), ph, "deg");
        ripple.push(Ripple {
            order: order.unwrap_or(0.0),
            amplitude: amp.unwrap_or(0.0),
            phase: ph.to_radians(),
        });
    }
    (e.0.len() == before).then(|| Machine {
        inertia: inertia.unwrap_or_default(),
        speed_loop: f_b.unwrap_or_default(),
        speed_loop_damping: zeta,
        eccentricity: ecc,
        eccentricity_phase: phase.to_radians(),
        rated_torque: rated,
        ripple,
    })
}
