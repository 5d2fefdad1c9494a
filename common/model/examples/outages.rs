//! A carrier's sensor out while the channels it carries read on (the INS down, the
//! hull-deformation system up): how well the carried channels' fall-back limits cover
//! the truth during the outage and after it. Simulates a preset sea with truth, runs the
//! direct model on every channel carried as `CARRY` says (the shipped pipeline's carries
//! by default), blanks `CARRIER` for `GAP_S` seconds every 120 s from 400 s, and prints
//! per channel and horizon, for the origins inside the outages, in zones after them and
//! all others (from 60 s after an outage): the rms error against the noise-free truth,
//! that over the rms published sd, and the 95 %/50 % coverage.
//!
//!   cargo run --release -p swellcast-model --example outages -- moderate 1-4 10
//!
//! Arguments: preset, seeds (`N` or `A-B`), GAP_S, CARRIER (default roll), CARRY
//! (default the shipped `launch/config/simulator.toml`'s), duration in seconds (default
//! 1800).

use std::process::ExitCode;
use swellcast_csv::is_circular;
use swellcast_model::carry::CarrySet;
use swellcast_model::direct::DirectSpec;
use swellcast_model::ShipModel;
use swellcast_sea::{SeaConfig, SeaGenerator, SeaSample};

const SHIPPED_CARRY: &str = "yaw=roll:0.0476514,def_bow=pitch:0.0093942,\
def_transverse=roll:0.00386322,def_mast=def_transverse:0.475257+roll:0.00110566";
const HORIZONS: [f64; 2] = [0.5, 1.0];
const FIRST_S: f64 = 400.0;
const EVERY_S: f64 = 120.0;
/// The zones after an outage end at these seconds after it.
const AFTER_S: [f64; 4] = [5.0, 15.0, 30.0, 60.0];

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("outages: {e}");
            eprintln!("usage: outages PRESET SEEDS GAP_S [CARRIER] [CARRY] [DURATION_S]");
            ExitCode::FAILURE
        }
    }
}

fn number<T: std::str::FromStr>(s: &str, what: &str) -> Result<T, String> {
    s.parse()
        .map_err(|_| format!("{what} {s:?} is not a number"))
}

/// Squared errors, squared sds and hits, per (zone, channel, horizon).
#[derive(Default, Clone, Copy)]
struct Tally {
    n: u64,
    se: f64,
    var: f64,
    in95: u64,
    in50: u64,
}

const ZONES: [&str; 6] = ["during", "0-5 s", "5-15 s", "15-30 s", "30-60 s", "steady"];

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let preset = args.first().map_or("moderate", String::as_str);
    let seeds = args.get(1).map_or("1", String::as_str);
    let (a, b) = match seeds.split_once('-') {
        Some((a, b)) => (number::<u64>(a, "seed")?, number::<u64>(b, "seed")?),
        None => {
            let s = number::<u64>(seeds, "seed")?;
            (s, s)
        }
    };
    let gap_s: f64 = number(args.get(2).map_or("10", String::as_str), "GAP_S")?;
    let carrier = args.get(3).map_or("roll", String::as_str);
    let carry = args.get(4).map_or(SHIPPED_CARRY, String::as_str);
    let duration: f64 = number(args.get(5).map_or("1800", String::as_str), "duration")?;
    let last = AFTER_S[AFTER_S.len() - 1];
    if !(gap_s > 0.0 && gap_s < EVERY_S - last && duration > FIRST_S) {
        return Err(format!(
            "GAP_S must be in (0, {}) s and the duration above {FIRST_S} s",
            EVERY_S - last
        ));
    }
    let cfg = SeaConfig::preset(preset).map_err(|e| e.to_string())?;
    let names: Vec<String> = cfg.channels.iter().map(|c| c.name.clone()).collect();
    let circular: Vec<bool> = names.iter().map(|n| is_circular(n)).collect();
    let cut = cfg
        .channel_index(carrier)
        .ok_or_else(|| format!("the {preset} sea has no channel {carrier:?}"))?;
    let nc = names.len();
    let mut tally = vec![Tally::default(); ZONES.len() * nc * HORIZONS.len()];
    for seed in a..=b {
        let set = CarrySet::parse(carry, &names, &circular).map_err(|e| e.to_string())?;
        let mut sea = SeaGenerator::new(&cfg, seed).map_err(|e| e.to_string())?;
        let dt = sea.dt();
        let specs: Vec<DirectSpec> = circular
            .iter()
            .map(|&c| DirectSpec::default_for_horizons(dt, c, &HORIZONS))
            .collect();
        let mut ship = ShipModel::direct(&specs, &HORIZONS, set).map_err(|e| e.to_string())?;
        let n = (duration / dt).round() as usize;
        let (every, first, gap) = (
            (EVERY_S / dt).round() as usize,
            (FIRST_S / dt).round() as usize,
            (gap_s / dt).round() as usize,
        );
        let after = AFTER_S.map(|s| (s / dt).round() as usize);
        // the zone of origin k: 0 inside an outage, then the zones after it, then steady
        let zone = |k: usize| {
            let r = k.checked_sub(first)? % every;
            if r < gap {
                return Some(0);
            }
            Some(1 + after.iter().take_while(|&&a| r - gap >= a).count())
        };
        let mut truth = vec![[0.0; swellcast_sea::MAX_CHANNELS]; n];
        // per origin, channel and horizon: (angle, sd, lo95, hi95, lo50, hi50)
        let mut preds = vec![[f64::NAN; 6]; n * nc * HORIZONS.len()];
        let mut sample = SeaSample::default();
        let mut values = vec![0.0; nc];
        for k in 0..n {
            sea.next(&mut sample);
            for c in 0..nc {
                truth[k][c] = sample.truth[c].angle;
                values[c] = sample.measured[c];
            }
            if zone(k) == Some(0) {
                values[cut] = f64::NAN;
            }
            ship.step(&values);
            for c in 0..nc {
                for (i, p) in ship.predictions(c).iter().enumerate() {
                    preds[(k * nc + c) * HORIZONS.len() + i] =
                        [p.angle, p.sd, p.lo95, p.hi95, p.lo50, p.hi50];
                }
            }
        }
        for k in 0..n {
            let Some(z) = zone(k) else { continue };
            for c in 0..nc {
                for (i, h) in HORIZONS.iter().enumerate() {
                    let l = (h / dt).round() as usize;
                    if k + l >= n {
                        continue;
                    }
                    let [angle, sd, lo95, hi95, lo50, hi50] =
                        preds[(k * nc + c) * HORIZONS.len() + i];
                    if !(angle.is_finite() && sd.is_finite()) {
                        continue;
                    }
                    let mut x = truth[k + l][c];
                    if circular[c] {
                        // the truth on the prediction's side of the wrap
                        x = angle + (x - angle + 180.0).rem_euclid(360.0) - 180.0;
                    }
                    let t = &mut tally[(z * nc + c) * HORIZONS.len() + i];
                    t.n += 1;
                    t.se += (x - angle).powi(2);
                    t.var += sd * sd;
                    t.in95 += u64::from(lo95 <= x && x <= hi95);
                    t.in50 += u64::from(lo50 <= x && x <= hi50);
                }
            }
        }
    }
    println!(
        "{preset} seeds {seeds}: {carrier} out for {gap_s} s every {EVERY_S} s from {FIRST_S} s; \
         per zone rms error (deg), rms error / rms sd, cov95, cov50 against the truth"
    );
    for (c, name) in names.iter().enumerate() {
        for (i, h) in HORIZONS.iter().enumerate() {
            let mut line = format!("{name:>15} {h:>3} s");
            for (z, zname) in ZONES.iter().enumerate() {
                let t = tally[(z * nc + c) * HORIZONS.len() + i];
                let m = t.n.max(1) as f64;
                if z == 0 && c == cut {
                    // its predictions repeated from before the outage: not scored
                    line += &format!("  {zname} -");
                    continue;
                }
                line += &format!(
                    "  {zname} {:.4} {:.2} {:.3} {:.3}",
                    (t.se / m).sqrt(),
                    (t.se / t.var).sqrt(),
                    t.in95 as f64 / m,
                    t.in50 as f64 / m
                );
            }
            println!("{line}");
        }
    }
    Ok(())
}
