//! `rotorlab reproduce`: the paper's Tables 3 and 4 and the saturation
//! experiment, beside the paper's numbers and an independent implementation's
//! (docs/model.md §8), and the points where the paper is wrong or silent.
#![allow(clippy::approx_constant)] // Table 4 prints 3.141; it is not π

use crate::axes::Axis;
use crate::control::dsc::FilterStart;
use crate::error::ConfigError;
use crate::scenarios::{self, CONTROLLERS};
use crate::sim::simulate;
use serde::Serialize;

/// The paper's comparison: the catalogue presets its Tables 3 and 4 report,
/// in its column order. This is data (the tables below are keyed by it), not
/// the list of controllers: presets beyond the paper's are not in its tables.
pub const TABLE_CONTROLLERS: [&str; 5] =
    ["pd", "lqr", "backstepping", "proposed-no-rbf", "proposed"];

/// Rows x, y, z, φ, θ, ψ; columns as [`TABLE_CONTROLLERS`]. The paper's Table 3
/// has no "no RBF" column.
const PAPER_TABLE3: [[Option<f64>; 5]; 6] = [
    [Some(1.673), Some(5.209), Some(0.65), None, Some(0.798)],
    [Some(1.03), Some(4.526), Some(0.237), None, Some(0.166)],
    [Some(2.502), Some(5.933), Some(2.019), None, Some(1.908)],
    [Some(0.061), Some(0.057), Some(0.018), None, Some(0.027)],
    [Some(0.157), Some(0.105), Some(0.018), None, Some(0.053)],
    [Some(0.549), Some(0.155), Some(0.09), None, Some(0.13)],
];
const PAPER_TABLE4: [[Option<f64>; 5]; 6] = [
    [
        Some(11.54),
        Some(8.554),
        Some(5.548),
        Some(3.071),
        Some(1.119),
    ],
    [
        Some(7.675),
        Some(5.531),
        Some(4.35),
        Some(2.501),
        Some(0.541),
    ],
    [
        Some(8.567),
        Some(3.141),
        Some(6.128),
        Some(3.88),
        Some(2.217),
    ],
    [
        Some(0.425),
        Some(0.31),
        Some(0.101),
        Some(0.108),
        Some(0.032),
    ],
    [
        Some(0.696),
        Some(0.55),
        Some(0.156),
        Some(0.194),
        Some(0.08),
    ],
    [
        Some(1.631),
        Some(1.129),
        Some(0.382),
        Some(0.394),
        Some(0.204),
    ],
];
/// An independent implementation of the spec (its section 8), same layout.
const INDEPENDENT_TABLE3: [[f64; 5]; 6] = [
    [1.394, 1.493, 0.3151, 0.3182, 0.3223],
    [1.107, 1.219, 0.09196, 0.09845, 0.113],
    [3.05, 2.403, 1.81, 1.777, 1.714],
    [0.02129, 0.01159, 0.01403, 0.008227, 0.009446],
    [0.0359, 0.02992, 0.02607, 0.01878, 0.02065],
    [0.2094, 0.1503, 0.1037, 0.09331, 0.1064],
];
const INDEPENDENT_TABLE4: [[f64; 5]; 6] = [
    [10.32, 9.941, 2.897, 2.897, 0.7158],
    [7.19, 7.353, 2.496, 2.504, 0.5598],
    [8.96, 9.04, 3.958, 3.937, 1.957],
    [0.382, 0.2952, 0.1025, 0.09777, 0.03053],
    [0.6012, 0.4828, 0.1691, 0.1614, 0.06065],
    [1.341, 1.075, 0.3898, 0.3808, 0.1876],
];

/// One number beside its references.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Cell {
    /// rotorlab's value.
    pub rotorlab: f64,
    /// The paper's value, if it gives one.
    #[cfg_attr(feature = "typescript", tsify(type = "number | null"))]
    pub paper: Option<f64>,
    /// (rotorlab − paper)/paper.
    #[cfg_attr(feature = "typescript", tsify(type = "number | null"))]
    pub paper_rel_diff: Option<f64>,
    /// The independent implementation's value (docs/model.md §8).
    pub independent: f64,
    /// (rotorlab − independent)/independent.
    pub independent_rel_diff: f64,
}

impl Cell {
    fn new(rotorlab: f64, paper: Option<f64>, independent: f64) -> Self {
        Self {
            rotorlab,
            paper,
            paper_rel_diff: paper.map(|p| (rotorlab - p) / p),
            independent,
            independent_rel_diff: (rotorlab - independent) / independent,
        }
    }
}

/// One DoF's row of an IAE table.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Row {
    /// x, y, z, phi, theta or psi.
    pub dof: &'static str,
    /// One cell per controller, in [`TABLE_CONTROLLERS`] order.
    pub cells: Vec<Cell>,
}

/// Table 3 or 4.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct IaeTable {
    /// "Table 3" or "Table 4".
    pub name: &'static str,
    /// Scenario id.
    pub scenario: &'static str,
    /// Controller ids, the column order.
    pub controllers: Vec<&'static str>,
    /// Controller labels, the column headings.
    pub labels: Vec<&'static str>,
    /// Rows x … ψ.
    pub rows: Vec<Row>,
}

/// One run of the saturation experiment.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct SaturationRow {
    /// Description of the variant.
    pub label: &'static str,
    /// Filter start.
    pub filter_start: FilterStart,
    /// Anti-saturation on?
    pub anti_saturation: bool,
    /// Peak U1 commanded, N.
    pub u1_cmd_peak: Cell,
    /// Peak U1 applied, N.
    pub u1_applied_peak: Cell,
    /// Time U1 spent saturated, s.
    pub u1_time_saturated: f64,
}

/// One anti-saturation scheme on scenario G (saturation that lasts; beyond the paper).
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct AntiWindupRow {
    /// Description of the scheme.
    pub label: &'static str,
    /// `eq27`, `none` or `compensating_signal`.
    pub scheme: &'static str,
    /// Peak U1 commanded, N.
    pub u1_cmd_peak: f64,
    /// The independent implementation's peak U1 commanded, where theory.md gives one.
    #[cfg_attr(feature = "typescript", tsify(type = "number | null"))]
    pub u1_cmd_peak_independent: Option<f64>,
    /// Time U1 spent saturated, s (every step).
    pub u1_time_saturated: f64,
    /// z IAE beside the independent implementation's (theory.md §4; no paper value).
    pub z_iae: Cell,
    /// Largest z − zd, m (0 when z never passes the reference).
    pub z_overshoot: f64,
    /// First and last trace time at which U1 was saturated, s (`null` if never).
    #[cfg_attr(feature = "typescript", tsify(type = "[number, number] | null"))]
    pub saturated_span: Option<(f64, f64)>,
    /// Time from the end of that span until |z − zd| stays within
    /// [`RECOVERY_BAND`] for the rest of the run, s (`null` if it never does).
    #[cfg_attr(feature = "typescript", tsify(type = "number | null"))]
    pub recovery_time: Option<f64>,
    /// Change of ‖θ̂_z‖ over the saturated span (trace rows).
    pub weight_growth: f64,
}

/// |z − zd| band that counts as recovered after saturation, m: 5 cm, a
/// twentieth of the 1-m-scale climb error and well above the settled error.
pub const RECOVERY_BAND: f64 = 0.05;

/// (label, id, anti_saturation, scheme, independent z IAE, independent peak U1).
type Scheme = (
    &'static str,
    &'static str,
    bool,
    crate::control::antisat::AntiSaturationScheme,
    f64,
    Option<f64>,
);

/// Scenario G with each anti-saturation scheme (Eq. 27, none, the compensating
/// signal), measured from full runs.
pub fn anti_windup_comparison() -> Result<Vec<AntiWindupRow>, ConfigError> {
    use crate::control::antisat::AntiSaturationScheme;
    let schemes: [Scheme; 3] = [
        (
            "Eq. 27 (the paper's λ)",
            "eq27",
            true,
            AntiSaturationScheme::Eq27,
            18.17,
            Some(138.8),
        ),
        (
            "none",
            "none",
            false,
            AntiSaturationScheme::Eq27,
            18.17,
            Some(366.5),
        ),
        (
            "compensating signal (Farrell et al. 2009)",
            "compensating_signal",
            true,
            AntiSaturationScheme::CompensatingSignal,
            18.27,
            None,
        ),
    ];
    let mut rows = Vec::new();
    for (label, scheme, on, kind, ind_iae, ind_peak) in schemes {
        let mut cfg = scenarios::config("G", "proposed")?;
        cfg.controller.proposed.anti_saturation = on;
        cfg.controller.proposed.anti_saturation_scheme = kind;
        let run = simulate(&cfg)?;
        let col = |n: &str| run.trace.column(n).unwrap_or(&[]);
        let (t, z, zd) = (col("t"), col("z"), col("z_ref"));
        let (cmd, app, norm) = (col("u1_cmd"), col("u1"), col("theta_norm_z"));
        let saturated: Vec<usize> = (0..cmd.len()).filter(|&i| cmd[i] != app[i]).collect();
        let span = saturated
            .first()
            .zip(saturated.last())
            .map(|(&a, &b)| (a, b));
        let err: Vec<f64> = z.iter().zip(zd).map(|(a, b)| a - b).collect();
        let recovery_time = span.and_then(|(_, end)| {
            let last_out = (end..err.len())
                .rev()
                .find(|&i| err[i].abs() > RECOVERY_BAND);
            match last_out {
                None => Some(0.0),
                Some(i) if i + 1 < err.len() => Some(t[i + 1] - t[end]),
                Some(_) => None,
            }
        });
        rows.push(AntiWindupRow {
            label,
            scheme,
            u1_cmd_peak: run.metrics.peak_cmd.u1,
            u1_cmd_peak_independent: ind_peak,
            u1_time_saturated: run.metrics.time_saturated.u1,
            z_iae: Cell::new(run.metrics.iae.z, None, ind_iae),
            z_overshoot: err.iter().copied().fold(0.0, crate::math::max),
            saturated_span: span.map(|(a, b)| (t[a], t[b])),
            recovery_time,
            weight_growth: span.map_or(0.0, |(a, b)| norm[b] - norm[a]),
        });
    }
    Ok(rows)
}

/// A point where the paper is wrong or leaves a choice open, and the config
/// option that concerns it.
#[derive(Clone, Copy, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct PaperNote {
    /// What the paper does.
    pub text: &'static str,
    /// The config field(s) concerned.
    pub option: &'static str,
}

/// The paper's Table 4 IAE of a catalogue preset on a DoF (scenario B), or
/// `None` where the paper prints none (controllers beyond its comparison).
pub fn paper_table4(controller: &str, axis: crate::axes::Axis) -> Option<f64> {
    let col = TABLE_CONTROLLERS.iter().position(|c| *c == controller)?;
    PAPER_TABLE4[axis.index()][col]
}

/// docs/model.md §7, which the CLI and the page both show.
pub const PAPER_NOTES: [PaperNote; 11] = [
    PaperNote {
        text: "Eq. 48's ±1.32 on Ux, Uy is twice what Eq. 47 implies (0.661). It never binds in these runs; rotorlab keeps 1.32 as printed.",
        option: "limits.uxy",
    },
    PaperNote {
        text: "With the filter started at a(0) = x̄2(0), as printed, nothing saturates (peak U1 in scenario C ≈ 40.6 N). Fig. 9 needs a(0) = 0, which scenario C uses.",
        option: "controller.proposed.filter_start",
    },
    PaperNote {
        text: "Eq. 27 can only shrink |λ|: the only correction is the jump λ = Δu/b when saturation starts, which decays within ~0.1 s. The applied U1 stays within 107 N because of the actuator limit, not because of λ.",
        option: "controller.proposed.anti_saturation",
    },
    PaperNote {
        text: "The scaling of λ is inconsistent between Eq. 28 (outside 1/b), Eq. 32 and the remark λ0 = Δu/b; rotorlab jumps to Δu/b by default.",
        option: "controller.proposed.lambda_jump",
    },
    PaperNote {
        text: "With η = 0.4 the attitude RBF estimates settle ~27 % short of the true disturbance (leakage bias), against the paper's \"small error\" (Fig. 8).",
        option: "controller.proposed.gains.*.eta",
    },
    PaperNote {
        text: "The paper gives no RBF centres, width, count or Γ. rotorlab uses a 5×5 grid on {−2, …, 2}, width 2, Γ = 0.1·I (x, y, z) and 1.0·I (φ, θ, ψ).",
        option: "controller.proposed.rbf_centres, rbf_width, gains.*.gamma",
    },
    PaperNote {
        text: "φd and θd have no analytic derivative; rotorlab uses a backward difference (options: zero, dirty derivative).",
        option: "cascade.attitude_ref_derivative",
    },
    PaperNote {
        text: "Eq. 7 does not say whether ψ is measured or desired; rotorlab uses the measured yaw.",
        option: "cascade.yaw_in_eq7",
    },
    PaperNote {
        text: "The paper's LQR column and Table 3's x and attitude values are not reproduced by any reading tried; its backstepping position numbers imply lower gains than Table 2. PD gains are inferred from the Table 4 − Table 3 offsets.",
        option: "controller.pd, controller.lqr, controller.backstepping",
    },
    PaperNote {
        text: "Beyond the paper (scenario F): with 1 cm of position noise, the backward difference of φd, θd drives the proposed controller's tilt commands to their ±30° limit within a second and the flight breaks down, with or without the RBF; with the dirty derivative it holds, and PD holds either way.",
        option: "cascade.attitude_ref_derivative",
    },
    PaperNote {
        text: "Beyond the paper (scenario G, U1 limit 8 N: about 2 s saturated): Eq. 27, no anti-saturation and the compensating signal of command-filtered backstepping (Farrell et al. 2009) fly within about 1 % of each other on z IAE, because the law has no integrator to wind up (DSC's filter is a first-order lag, θ̂ leaks). Eq. 27 changes mainly the commanded peak (366.5 → 138.8 N), not the flight.",
        option: "controller.proposed.anti_saturation_scheme",
    },
];

/// A qualitative claim of the paper and whether rotorlab's numbers bear it out.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Claim {
    /// The claim.
    pub text: String,
    /// Whether it holds here.
    pub holds: bool,
}

/// Everything `reproduce` prints.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Reproduction {
    /// Table 3 (scenario A).
    pub table3: IaeTable,
    /// Table 4 (scenario B).
    pub table4: IaeTable,
    /// Scenario C, peak U1.
    pub saturation: Vec<SaturationRow>,
    /// Scenario G (beyond the paper): the anti-saturation schemes side by side.
    pub anti_windup: Vec<AntiWindupRow>,
    /// The paper's claims, checked.
    pub claims: Vec<Claim>,
    /// docs/model.md §7.
    pub notes: Vec<PaperNote>,
}

fn table(
    name: &'static str,
    scenario: &'static str,
    paper: &[[Option<f64>; 5]; 6],
    indep: &[[f64; 5]; 6],
) -> Result<(IaeTable, Vec<[f64; 6]>), ConfigError> {
    let mut iae = Vec::new();
    for c in TABLE_CONTROLLERS {
        let r = simulate(&scenarios::config(scenario, c)?)?;
        iae.push(r.metrics.iae.as_array().map(|v| *v));
    }
    let rows = (0..6)
        .map(|d| Row {
            dof: Axis::ALL[d].id(),
            cells: (0..5)
                .map(|c| Cell::new(iae[c][d], paper[d][c], indep[d][c]))
                .collect(),
        })
        .collect();
    let labels = TABLE_CONTROLLERS
        .iter()
        .map(|id| {
            CONTROLLERS
                .iter()
                .find(|p| p.id == *id)
                .map_or(*id, |p| p.label)
        })
        .collect();
    Ok((
        IaeTable {
            name,
            scenario,
            controllers: TABLE_CONTROLLERS.to_vec(),
            labels,
            rows,
        },
        iae,
    ))
}

/// The paper's and the independent implementation's IAE for a scenario's
/// table, without simulating: for pages that show them beside their own runs.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct ReferenceTable {
    /// "Table 3" or "Table 4".
    pub name: &'static str,
    /// Scenario id.
    pub scenario: &'static str,
    /// Controller ids, the column order.
    pub controllers: [&'static str; 5],
    /// Per DoF (x … ψ): the paper's value per controller (null where it gives none).
    #[cfg_attr(feature = "typescript", tsify(type = "[string, (number | null)[]][]"))]
    pub paper: Vec<(&'static str, [Option<f64>; 5])>,
    /// Per DoF: the independent implementation's value per controller.
    pub independent: Vec<(&'static str, [f64; 5])>,
}

/// The reference IAE table of scenario `A` (Table 3) or `B` (Table 4); `None` for others.
pub fn reference_table(scenario: &str) -> Option<ReferenceTable> {
    let (name, id, paper, indep) = match scenario.to_ascii_uppercase().as_str() {
        "A" => ("Table 3", "A", &PAPER_TABLE3, &INDEPENDENT_TABLE3),
        "B" => ("Table 4", "B", &PAPER_TABLE4, &INDEPENDENT_TABLE4),
        _ => return None,
    };
    Some(ReferenceTable {
        name,
        scenario: id,
        controllers: TABLE_CONTROLLERS,
        paper: (0..6).map(|d| (Axis::ALL[d].id(), paper[d])).collect(),
        independent: (0..6).map(|d| (Axis::ALL[d].id(), indep[d])).collect(),
    })
}

/// Runs every experiment of the paper.
pub fn reproduce() -> Result<Reproduction, ConfigError> {
    let (table3, _) = table("Table 3", "A", &PAPER_TABLE3, &INDEPENDENT_TABLE3)?;
    let (table4, iae4) = table("Table 4", "B", &PAPER_TABLE4, &INDEPENDENT_TABLE4)?;

    let variants: [(&'static str, FilterStart, bool, f64, f64); 3] = [
        (
            "a(0) = 0, without anti-saturation (Fig. 9)",
            FilterStart::Zero,
            false,
            366.5,
            107.0,
        ),
        (
            "a(0) = 0, with anti-saturation (Fig. 10)",
            FilterStart::Zero,
            true,
            197.8,
            107.0,
        ),
        (
            "a(0) = x̄2(0) as printed, with anti-saturation",
            FilterStart::Xbar2,
            true,
            40.57,
            40.57,
        ),
    ];
    let mut saturation = Vec::new();
    for (label, fs, on, ind_cmd, ind_app) in variants {
        let mut cfg = scenarios::config("C", "proposed")?;
        cfg.controller.proposed.filter_start = fs;
        cfg.controller.proposed.anti_saturation = on;
        let m = simulate(&cfg)?.metrics;
        saturation.push(SaturationRow {
            label,
            filter_start: fs,
            anti_saturation: on,
            u1_cmd_peak: Cell::new(m.peak_cmd.u1, None, ind_cmd),
            u1_applied_peak: Cell::new(
                m.peak_applied.u1,
                Some(107.0).filter(|_| fs == FilterStart::Zero),
                ind_app,
            ),
            u1_time_saturated: m.time_saturated.u1,
        });
    }

    let best = 4; // "proposed" column
    let lowest = (0..6).all(|d| {
        (0..5)
            .filter(|&c| c != best)
            .all(|c| iae4[best][d] < iae4[c][d])
    });
    let worse_without = (0..6).all(|d| iae4[3][d] > iae4[best][d]);
    let claims = vec![
        Claim { text: "Under the disturbance (Table 4) the proposed controller with RBF has the lowest IAE of all five in every DoF".into(), holds: lowest },
        Claim { text: "Without the RBF estimate the proposed controller is worse in every DoF (Table 4)".into(), holds: worse_without },
        Claim {
            text: "Without anti-saturation the commanded U1 exceeds 107 N; the applied U1 never does (Figs. 9–10)".into(),
            holds: saturation[0].u1_cmd_peak.rotorlab > 107.0 && saturation.iter().all(|s| s.u1_applied_peak.rotorlab <= 107.0),
        },
    ];
    Ok(Reproduction {
        table3,
        table4,
        saturation,
        anti_windup: anti_windup_comparison()?,
        claims,
        notes: PAPER_NOTES.to_vec(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's columns are catalogued presets, each once.
    #[test]
    fn table_columns_are_catalogued_presets() {
        for (i, id) in TABLE_CONTROLLERS.iter().enumerate() {
            assert!(
                scenarios::controller(id).is_ok(),
                "{id} is not in the catalogue"
            );
            assert!(!TABLE_CONTROLLERS[..i].contains(id), "{id} twice");
        }
    }
}
