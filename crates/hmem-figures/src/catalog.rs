//! Every figure: its id, caption, panels with the paper's axes, and which scenes (in
//! `fixtures/scenes/paper/`, see its README) give which curve under which legend label.
//!
//! Nothing is computed here: [`mod@crate::compute`] runs the scenes, [`mod@crate::render`] draws.

use hmem_physics::{Fibre, MagnetModel, Wrinkling};

/// What an axis shows (all non-dimensional as in the paper, Appendix A).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// t* = t / tv.
    Time,
    /// p* = p R0 / (G H).
    Pressure,
    /// r* = R / R0, the reference radius (the paper's abscissa of Figs. 11, 13, 14).
    ReferenceRadius,
    /// r / R0, the deformed radius (the abscissa of the shapes).
    Radius,
    /// z* = z / R0: the height above the ring plane (at the pole: the deflection).
    Height,
    /// φ, the angle of the meridian to the horizontal, in degrees.
    Angle,
    Lambda1,
    Lambda2,
    /// The material hoop stretch (the natural width in a relaxed wrinkled zone; λ2 elsewhere).
    Lambda2Material,
    /// The inner end r* of the first wrinkled zone (the wrinkle front).
    WrinkleFront,
    /// ξ, the dashpot stretch (at the pole ξ1 = ξ2).
    Xi,
    /// σ1* = σ1 / G, true meridional stress.
    Sigma1,
    /// σ2* = σ2 / G, true hoop stress.
    Sigma2,
    /// V / R0³.
    Volume,
    /// B_applied in tesla.
    AppliedField,
}

impl Quantity {
    /// The axis label, in the paper's notation.
    pub fn label(self) -> &'static str {
        match self {
            Self::Time => "t*",
            Self::Pressure => "p*",
            Self::ReferenceRadius => "r*",
            Self::Radius => "r / R₀",
            Self::Height => "z*",
            Self::Angle => "φ (°)",
            Self::Lambda1 => "λ₁",
            Self::Lambda2 => "λ₂",
            Self::Lambda2Material => "λ₂ (material)",
            Self::WrinkleFront => "r* of the wrinkle front",
            Self::Xi => "ξ",
            Self::Sigma1 => "σ₁*",
            Self::Sigma2 => "σ₂*",
            Self::Volume => "V / R₀³",
            Self::AppliedField => "B_applied (T)",
        }
    }
}

/// A change applied to a scene before it is run: how one scene file serves a sweep or the
/// magnet-model comparison.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Variation {
    /// Replaces `magnet.model`.
    pub model: Option<MagnetModel>,
    /// Replaces `magnet.fibre`.
    pub fibre: Option<Fibre>,
    /// Replaces `wrinkling`.
    pub wrinkling: Option<Wrinkling>,
    /// Replaces `magnet.applied_field` (T; the scene's magnet must be given in tesla).
    pub applied_field: Option<f64>,
    /// Replaces `pressure` by a constant.
    pub pressure: Option<f64>,
    /// Drops `time`: the equilibrium at t = 0 only.
    pub equilibrium_only: bool,
}

/// A scene file (relative to the scene directory) with the change applied to it.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneRef {
    pub file: &'static str,
    pub vary: Variation,
}

impl SceneRef {
    pub fn file(file: &'static str) -> Self {
        Self {
            file,
            vary: Variation::default(),
        }
    }

    pub fn with(file: &'static str, vary: Variation) -> Self {
        Self { file, vary }
    }
}

/// Which state of a scene a profile is taken from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum At {
    /// The equilibrium of a scene without `time`, or t = 0 of a history.
    Initial,
    /// The state of the history at this time (added to its output times); no curve if the
    /// history lost equilibrium before.
    Time(f64),
    /// One curve per output time of the scene's own `time.outputs` reached, and the fold
    /// state if equilibrium is lost: a panel of shapes. Labels `t* = …`.
    Outputs,
}

/// A uniform grid of values, ends included (a quick [`crate::Resolution`] may take fewer).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub start: f64,
    pub end: f64,
    pub points: usize,
}

/// What a curve plots from its scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Series {
    /// A quantity of the scene's creep history against t*: λ1, ξ, σ1 or z at the pole, or
    /// the wrinkle front. The curve ends at the instability time, marked, if equilibrium is
    /// lost.
    PoleHistory(Quantity),
    /// A field along the radius: `y` against `x` (`ReferenceRadius` or `Radius`).
    Profile { x: Quantity, y: Quantity, at: At },
    /// A quantity at the pole against p*, the scene solved at t = 0 at every pressure of the
    /// range (the curve ends where the range passes the limit pressure).
    PressureSweep { y: Quantity, pressures: Range },
}

/// One curve: its legend label, its scene and what it plots.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub label: String,
    pub scene: SceneRef,
    pub series: Series,
}

/// The volume over a grid of (p*, B_applied): the scene at t = 0 with both replaced.
#[derive(Clone, Debug, PartialEq)]
pub struct MapSpec {
    pub scene: &'static str,
    /// The base scene for B_applied > 0, if it differs (the paper's Ba > 0 results need
    /// another remanence, docs/reproduction.md).
    pub scene_positive: Option<&'static str>,
    pub pressures: Range,
    pub fields: Range,
}

impl MapSpec {
    /// The base scene of a point with applied field `b`.
    pub fn scene_for(&self, b: f64) -> &'static str {
        match self.scene_positive {
            Some(plus) if b > 0.0 => plus,
            _ => self.scene,
        }
    }
}

/// What a panel holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Content {
    Lines(Vec<Curve>),
    /// A filled map of the volume with contour lines (Fig. 19).
    VolumeMap(MapSpec),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// "(a)", "(b)", … or "" for a single panel.
    pub label: &'static str,
    /// A few words over the panel (e.g. "p* = 0.9"); may be empty.
    pub title: String,
    pub x: Quantity,
    pub y: Quantity,
    pub content: Content,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// `fig08`, … or `models`: the file stem of the rendered figure.
    pub id: &'static str,
    pub caption: &'static str,
    /// Panels per row of the layout.
    pub columns: usize,
    pub panels: Vec<Panel>,
}

impl Figure {
    /// Every scene file the figure reads.
    pub fn scene_files(&self) -> Vec<&'static str> {
        let mut files: Vec<&'static str> = Vec::new();
        for p in &self.panels {
            let mut add = |f: &'static str| {
                if !files.contains(&f) {
                    files.push(f);
                }
            };
            match &p.content {
                Content::Lines(curves) => curves.iter().for_each(|c| add(c.scene.file)),
                Content::VolumeMap(m) => {
                    add(m.scene);
                    if let Some(plus) = m.scene_positive {
                        add(plus);
                    }
                }
            }
        }
        files
    }
}

/// The ids of every figure, in order.
pub fn ids() -> Vec<&'static str> {
    figures().iter().map(|f| f.id).collect()
}

/// The figure with this id.
pub fn figure(id: &str) -> Option<Figure> {
    figures().into_iter().find(|f| f.id == id)
}

/// The paper's four pole panels (a) λ1, (b) ξ, (c) σ1*, (d) z* (Figs. 5, 8, 10, 16, 17).
const POLE_PANELS: [(&str, Quantity); 4] = [
    ("(a)", Quantity::Lambda1),
    ("(b)", Quantity::Xi),
    ("(c)", Quantity::Sigma1),
    ("(d)", Quantity::Height),
];

/// Panels of pole quantities against t*, one curve per scene.
fn pole_history(
    quantities: &[(&'static str, Quantity)],
    title: &str,
    scenes: &[(&'static str, &str)],
) -> Vec<Panel> {
    quantities
        .iter()
        .map(|&(label, q)| Panel {
            label,
            title: title.to_string(),
            x: Quantity::Time,
            y: q,
            content: Content::Lines(
                scenes
                    .iter()
                    .map(|&(file, name)| Curve {
                        label: name.to_string(),
                        scene: SceneRef::file(file),
                        series: Series::PoleHistory(q),
                    })
                    .collect(),
            ),
        })
        .collect()
}

/// A panel of profiles `y(x)` at t = 0, one curve per scene.
fn profiles(
    label: &'static str,
    title: &str,
    x: Quantity,
    y: Quantity,
    scenes: &[(&'static str, &str)],
) -> Panel {
    Panel {
        label,
        title: title.to_string(),
        x,
        y,
        content: Content::Lines(
            scenes
                .iter()
                .map(|&(file, name)| Curve {
                    label: name.to_string(),
                    scene: SceneRef::file(file),
                    series: Series::Profile {
                        x,
                        y,
                        at: At::Initial,
                    },
                })
                .collect(),
        ),
    }
}

/// A panel of shapes (or another field against r) at the scene's output times.
fn at_outputs(
    label: &'static str,
    title: &str,
    x: Quantity,
    y: Quantity,
    file: &'static str,
) -> Panel {
    Panel {
        label,
        title: title.to_string(),
        x,
        y,
        content: Content::Lines(vec![Curve {
            label: String::new(),
            scene: SceneRef::file(file),
            series: Series::Profile {
                x,
                y,
                at: At::Outputs,
            },
        }]),
    }
}

/// A panel of a pole quantity against p*, one curve per scene.
fn sweep(
    label: &'static str,
    title: &str,
    y: Quantity,
    pressures: Range,
    scenes: &[(&'static str, &str)],
) -> Panel {
    Panel {
        label,
        title: title.to_string(),
        x: Quantity::Pressure,
        y,
        content: Content::Lines(
            scenes
                .iter()
                .map(|&(file, name)| Curve {
                    label: name.to_string(),
                    scene: SceneRef::with(
                        file,
                        Variation {
                            equilibrium_only: true,
                            ..Variation::default()
                        },
                    ),
                    series: Series::PressureSweep { y, pressures },
                })
                .collect(),
        ),
    }
}

/// The same scene with wrinkles flagged (the paper's model) or relaxed (tension-field theory).
fn wrinkled(file: &'static str, wrinkling: Wrinkling) -> SceneRef {
    SceneRef::with(
        file,
        Variation {
            wrinkling: Some(wrinkling),
            ..Variation::default()
        },
    )
}

/// A curve of `y` against `x` at t = 0 with wrinkles flagged or relaxed.
fn wrinkling_profile(
    file: &'static str,
    wrinkling: Wrinkling,
    x: Quantity,
    y: Quantity,
    label: &str,
) -> Curve {
    Curve {
        label: label.to_string(),
        scene: wrinkled(file, wrinkling),
        series: Series::Profile {
            x,
            y,
            at: At::Initial,
        },
    }
}

/// The `wrinkling` figure: the paper's Fig. 11 scene flagged against relaxed, and the
/// wrinkle front of its Fig. 12 history in both models.
fn wrinkling_figure() -> Figure {
    use Quantity::*;
    use Wrinkling::{Flagged, Relaxed};
    const FIG11: &str = "fig11_ba0.1.json";
    const FIG12: &str = "fig12_ba0.1.json";
    let panel = |label, title: &str, y, curves| Panel {
        label,
        title: title.to_string(),
        x: ReferenceRadius,
        y,
        content: Content::Lines(curves),
    };
    Figure {
        id: "wrinkling",
        caption: "Wrinkled zones solved, not only flagged (not in the paper; docs/model.md §6). \
                  The paper's Fig. 11 scene (p* = 0.6, Ba = 0.1 T, qu2024, t* = 0) in the paper's \
                  model, which carries a compressive hoop stress near the rim, and with the energy \
                  relaxed by tension-field theory, where the membrane wrinkles and σ₂ = 0: \
                  (a) σ₂*, (b) the geometric hoop stretch r/R and the material one (the natural \
                  width inside the zone). (c) The wrinkle front of the Fig. 12 history (p* = 0.6, \
                  Ba = 0.1 T) against t* in both models.",
        columns: 3,
        panels: vec![
            panel(
                "(a)",
                "p* = 0.6, t* = 0",
                Sigma2,
                vec![
                    wrinkling_profile(FIG11, Flagged, ReferenceRadius, Sigma2, "flagged (paper)"),
                    wrinkling_profile(FIG11, Relaxed, ReferenceRadius, Sigma2, "relaxed"),
                ],
            ),
            panel(
                "(b)",
                "p* = 0.6, t* = 0",
                Lambda2,
                vec![
                    wrinkling_profile(FIG11, Flagged, ReferenceRadius, Lambda2, "flagged: r/R"),
                    wrinkling_profile(FIG11, Relaxed, ReferenceRadius, Lambda2, "relaxed: r/R"),
                    wrinkling_profile(
                        FIG11,
                        Relaxed,
                        ReferenceRadius,
                        Lambda2Material,
                        "relaxed: material",
                    ),
                ],
            ),
            Panel {
                label: "(c)",
                title: "p* = 0.6".to_string(),
                x: Time,
                y: WrinkleFront,
                content: Content::Lines(
                    [(Flagged, "flagged (paper)"), (Relaxed, "relaxed")]
                        .into_iter()
                        .map(|(w, label)| Curve {
                            label: label.to_string(),
                            scene: wrinkled(FIG12, w),
                            series: Series::PoleHistory(WrinkleFront),
                        })
                        .collect(),
                ),
            },
        ],
    }
}

/// Every figure, in the paper's order, then `models` and `wrinkling`.
pub fn figures() -> Vec<Figure> {
    use Quantity::*;
    vec![
        Figure {
            id: "fig05",
            caption: "Figure 5. Convergence of the paper's procedure (improved Euler in time, fixed radial \
                      grid, shooting; hmem's `paper` time method) in Δt* and the radial step ΔR*: (a) λ₁, \
                      (b) ξ, (c) σ₁*, (d) z* at the pole, p* = 0.8 without field; hmem's adaptive \
                      method as the reference.",
            columns: 2,
            panels: pole_history(
                &POLE_PANELS,
                "p* = 0.8",
                &[
                    ("fig05_dt0.5_n100.json", "Δt* = 0.5, ΔR* = 0.01"),
                    ("fig05_dt0.2_n100.json", "Δt* = 0.2, ΔR* = 0.01"),
                    ("fig05_dt0.1_n100.json", "Δt* = 0.1, ΔR* = 0.01"),
                    ("fig05_dt0.1_n200.json", "Δt* = 0.1, ΔR* = 0.005"),
                    ("fig05_dt0.05_n200.json", "Δt* = 0.05, ΔR* = 0.005"),
                    ("fig05_adaptive.json", "adaptive (reference)"),
                ],
            ),
        },
        Figure {
            id: "fig06",
            caption: "Figure 6 (b). Pole deflection z* against p* from 0.215 to 0.300 under Br = 0.1133 T, \
                      B_applied = 0.02 T (B* = 0.0354), hyperelastic, t* = 0 (the paper compares with \
                      COMSOL; its points are not given as numbers).",
            columns: 1,
            panels: vec![sweep(
                "",
                "Br = 0.1133 T, B_applied = 0.02 T",
                Height,
                Range {
                    start: 0.215,
                    end: 0.300,
                    points: 11,
                },
                &[("fig06_base.json", "hmem")],
            )],
        },
        Figure {
            id: "fig08",
            caption: "Figure 8. Evolution of (a) λ₁, (b) the dashpot stretch ξ, (c) σ₁*, (d) z* at the \
                      centre of the membrane under different p* (B_applied = 0). A cross marks the loss \
                      of equilibrium.",
            columns: 2,
            panels: pole_history(
                &POLE_PANELS,
                "B_applied = 0",
                &[
                    ("fig08_p0.8.json", "p* = 0.8"),
                    ("fig08_p0.9.json", "p* = 0.9"),
                    ("fig08_p1.0.json", "p* = 1.0"),
                ],
            ),
        },
        Figure {
            id: "fig09",
            caption: "Figure 9. The shape of the membrane at several t* under (a) p* = 0.9 and (b) \
                      p* = 1.0 (B_applied = 0); for p* = 1.0 the last shape is the fold state where \
                      equilibrium is lost.",
            columns: 2,
            panels: vec![
                at_outputs("(a)", "p* = 0.9", Radius, Height, "fig09_p0.9.json"),
                at_outputs("(b)", "p* = 1.0", Radius, Height, "fig09_p1.0.json"),
            ],
        },
        Figure {
            id: "fig10",
            caption: "Figure 10. Evolution of (a) λ₁, (b) ξ, (c) σ₁*, (d) z* at the centre of the \
                      membrane under different B_applied (p* = 0.6). \
                      Ba > 0: the effective remanence fitted in docs/reproduction.md.",
            columns: 2,
            panels: pole_history(
                &POLE_PANELS,
                "p* = 0.6",
                &[
                    ("fig10_ba0.02.json", "B_applied = 0.02 T"),
                    ("fig10_ba0.06.json", "B_applied = 0.06 T"),
                    ("fig10_ba0.1.json", "B_applied = 0.1 T"),
                ],
            ),
        },
        Figure {
            id: "fig11",
            caption: "Figure 11. Hyperelastic deformation (t* = 0) under different B_applied (p* = 0.6) \
                      along the reference radius r*: (a) λ₁, (b) λ₂, (c) σ₁*, (d) σ₂*. \
                      Ba > 0: the effective remanence fitted in docs/reproduction.md.",
            columns: 2,
            panels: [
                ("(a)", Lambda1),
                ("(b)", Lambda2),
                ("(c)", Sigma1),
                ("(d)", Sigma2),
            ]
            .iter()
            .map(|&(label, q)| profiles(label, "p* = 0.6", ReferenceRadius, q, FIG11))
            .collect(),
        },
        Figure {
            id: "fig12",
            caption: "Figure 12. The shape of the membrane at several t* under p* = 0.6, \
                      B_applied = 0.1 T. \
                      Ba > 0: the effective remanence fitted in docs/reproduction.md.",
            columns: 1,
            panels: vec![at_outputs(
                "",
                "p* = 0.6, B_applied = 0.1 T",
                Radius,
                Height,
                "fig12_ba0.1.json",
            )],
        },
        Figure {
            id: "fig13",
            caption: "Figure 13. The hoop stress σ₂* along r* at t* = 0 under p* = 0.8: (a) k = 1, \
                      (b) k = 1.1. \
                      Ba > 0: the effective remanence fitted in docs/reproduction.md.",
            columns: 2,
            panels: vec![
                profiles("(a)", "p* = 0.8, k = 1", ReferenceRadius, Sigma2, FIG13A),
                profiles("(b)", "p* = 0.8, k = 1.1", ReferenceRadius, Sigma2, FIG13B),
            ],
        },
        Figure {
            id: "fig14",
            caption: "Figure 14. σ₁* and σ₂* along r* at t* = 0 under p* = 0.8 and G = 300 kPa: (a) σ₁*, \
                      (b) σ₂* for k = 1; (c) σ₁*, (d) σ₂* for k = 1.1. \
                      Ba > 0: the effective remanence fitted in docs/reproduction.md.",
            columns: 2,
            panels: vec![
                profiles(
                    "(a)",
                    "k = 1, G = 300 kPa",
                    ReferenceRadius,
                    Sigma1,
                    FIG14AB,
                ),
                profiles(
                    "(b)",
                    "k = 1, G = 300 kPa",
                    ReferenceRadius,
                    Sigma2,
                    FIG14AB,
                ),
                profiles(
                    "(c)",
                    "k = 1.1, G = 300 kPa",
                    ReferenceRadius,
                    Sigma1,
                    FIG14CD,
                ),
                profiles(
                    "(d)",
                    "k = 1.1, G = 300 kPa",
                    ReferenceRadius,
                    Sigma2,
                    FIG14CD,
                ),
            ],
        },
        Figure {
            id: "fig15",
            caption: "Figure 15. (a) The height z* and (b) the angle φ of the meridian against the \
                      deformed radius under p* = 0.8, B_applied = 0.1 T at t* = 0, 2, 5, 10 and 40. \
                      Ba > 0: the effective remanence fitted in docs/reproduction.md.",
            columns: 2,
            panels: vec![
                at_outputs(
                    "(a)",
                    "p* = 0.8, B_applied = 0.1 T",
                    Radius,
                    Height,
                    "fig15_ba0.1.json",
                ),
                at_outputs(
                    "(b)",
                    "p* = 0.8, B_applied = 0.1 T",
                    Radius,
                    Angle,
                    "fig15_ba0.1.json",
                ),
            ],
        },
        Figure {
            id: "fig16",
            caption: "Figure 16. Evolution of (a) λ₁, (b) ξ, (c) σ₁*, (d) z* at the centre of the \
                      membrane under different B_applied along +z (p* = 0.9). \
                      Ba > 0: the effective remanence fitted in docs/reproduction.md.",
            columns: 2,
            panels: pole_history(
                &POLE_PANELS,
                "p* = 0.9",
                &[
                    ("fig16_ba0.json", "B_applied = 0"),
                    ("fig16_ba0.02.json", "B_applied = 0.02 T"),
                    ("fig16_ba0.06.json", "B_applied = 0.06 T"),
                    ("fig16_ba0.1.json", "B_applied = 0.1 T"),
                ],
            ),
        },
        Figure {
            id: "fig17",
            caption: "Figure 17. Evolution of (a) λ₁, (b) ξ, (c) σ₁*, (d) z* at the centre of the \
                      membrane under reversed fields (p* = 1.0).",
            columns: 2,
            panels: pole_history(
                &POLE_PANELS,
                "p* = 1.0",
                &[
                    ("fig17_ba0.json", "B_applied = 0"),
                    ("fig17_ba-0.1.json", "B_applied = −0.1 T"),
                    ("fig17_ba-0.2.json", "B_applied = −0.2 T"),
                    ("fig17_ba-0.3.json", "B_applied = −0.3 T"),
                ],
            ),
        },
        Figure {
            id: "fig18",
            caption: "Figure 18. (a) λ₁, (b) z*, (c) σ₁* at the centre of the membrane against t*, and \
                      (d) its shape at t* = 40, under different B_applied (p* = 0.8): a field along +z \
                      enhances the inflation, a reversed one suppresses it. \
                      Ba > 0: the effective remanence fitted in docs/reproduction.md.",
            columns: 2,
            panels: {
                let mut panels = pole_history(
                    &[("(a)", Lambda1), ("(b)", Height), ("(c)", Sigma1)],
                    "p* = 0.8",
                    FIG18,
                );
                panels.push(Panel {
                    label: "(d)",
                    title: "p* = 0.8, t* = 40".to_string(),
                    x: Radius,
                    y: Height,
                    content: Content::Lines(
                        FIG18
                            .iter()
                            .map(|&(file, name)| Curve {
                                label: name.to_string(),
                                scene: SceneRef::file(file),
                                series: Series::Profile {
                                    x: Radius,
                                    y: Height,
                                    at: At::Time(40.0),
                                },
                            })
                            .collect(),
                    ),
                });
                panels
            },
        },
        Figure {
            id: "fig19",
            caption: "Figure 19. Contours of the enclosed volume V / R₀³ over (p*, B_applied), \
                      hyperelastic (t* = 0), qu2024, G = 71.7 kPa, Br = 0.143 T for Ba ≤ 0 and \
                      the effective 1.176 T for Ba > 0 (docs/reproduction.md).",
            columns: 1,
            panels: vec![Panel {
                label: "",
                title: String::new(),
                x: Pressure,
                y: AppliedField,
                content: Content::VolumeMap(MapSpec {
                    scene: "fig19_base.json",
                    scene_positive: Some("fig19_base_plus.json"),
                    pressures: Range {
                        start: 0.1,
                        end: 1.0,
                        points: 37,
                    },
                    fields: Range {
                        start: -0.1,
                        end: 0.1,
                        points: 41,
                    },
                }),
            }],
        },
        Figure {
            id: "models",
            caption: "The three magnetic energies on one scene (not in the paper): pole deflection z* \
                      against p* at t* = 0 for B_applied = −0.02, 0, 0.02 T (Br = 0.143 T, G = 71.7 kPa): \
                      (a) qu2024, the paper's printed (κ/2)λ₃²; (b) zhao2019 and (c) yan2023 with the \
                      free fibre (the membrane limits of −m (F N₃)·e_z and −m (R N₃)·e_z, hmem's default); \
                      (d) zhao2019, −m λ₃ cos φ, and (e) yan2023, −m cos φ, with the fibre kept normal. \
                      The models disagree in the sign of the field's effect; the free fibre raises z* by \
                      O(m²), at most 0.5 % here (m = ±0.032, at low p*).",
            columns: 3,
            panels: [
                ("(a)", MagnetModel::Qu2024, Fibre::Free),
                ("(b)", MagnetModel::Zhao2019, Fibre::Free),
                ("(c)", MagnetModel::Yan2023, Fibre::Free),
                ("(d)", MagnetModel::Zhao2019, Fibre::Normal),
                ("(e)", MagnetModel::Yan2023, Fibre::Normal),
            ]
            .iter()
            .map(|&(label, model, fibre)| models_panel(label, model, fibre))
            .collect(),
        },
        wrinkling_figure(),
    ]
}

const FIG11: &[(&str, &str)] = &[
    ("fig11_ba0.02.json", "B_applied = 0.02 T"),
    ("fig11_ba0.06.json", "B_applied = 0.06 T"),
    ("fig11_ba0.1.json", "B_applied = 0.1 T"),
];

const FIG13A: &[(&str, &str)] = &[
    ("fig13a_ba0.02.json", "B_applied = 0.02 T"),
    ("fig13a_ba0.06.json", "B_applied = 0.06 T"),
    ("fig13a_ba0.1.json", "B_applied = 0.1 T"),
];

const FIG13B: &[(&str, &str)] = &[
    ("fig13b_ba0.02.json", "B_applied = 0.02 T"),
    ("fig13b_ba0.06.json", "B_applied = 0.06 T"),
    ("fig13b_ba0.1.json", "B_applied = 0.1 T"),
];

const FIG14AB: &[(&str, &str)] = &[
    ("fig14ab_ba0.02.json", "B_applied = 0.02 T"),
    ("fig14ab_ba0.06.json", "B_applied = 0.06 T"),
    ("fig14ab_ba0.1.json", "B_applied = 0.1 T"),
];

const FIG14CD: &[(&str, &str)] = &[
    ("fig14cd_ba0.02.json", "B_applied = 0.02 T"),
    ("fig14cd_ba0.06.json", "B_applied = 0.06 T"),
    ("fig14cd_ba0.1.json", "B_applied = 0.1 T"),
];

const FIG18: &[(&str, &str)] = &[
    ("fig18_ba-0.1.json", "B_applied = −0.1 T"),
    ("fig18_ba-0.06.json", "B_applied = −0.06 T"),
    ("fig18_ba-0.02.json", "B_applied = −0.02 T"),
    ("fig18_ba0.json", "B_applied = 0"),
    ("fig18_ba0.02.json", "B_applied = 0.02 T"),
    ("fig18_ba0.06.json", "B_applied = 0.06 T"),
    ("fig18_ba0.1.json", "B_applied = 0.1 T"),
];

/// The applied fields of the `models` figure, T, and their legend labels.
pub const MODEL_FIELDS: [(f64, &str); 3] = [
    (-0.02, "B_applied = −0.02 T"),
    (0.0, "B_applied = 0"),
    (0.02, "B_applied = 0.02 T"),
];

/// One panel of `models`: z* against p* for the fields of [`MODEL_FIELDS`] under one model
/// and fibre, from the Fig. 19 base scene (hyperelastic, magnet in tesla).
fn models_panel(label: &'static str, model: MagnetModel, fibre: Fibre) -> Panel {
    let pressures = Range {
        start: 0.05,
        end: 1.85,
        points: 37,
    };
    Panel {
        label,
        title: match (model, fibre) {
            (MagnetModel::Qu2024, _) => model.name().to_string(),
            _ => format!("{}, {} fibre", model.name(), fibre.name()),
        },
        x: Quantity::Pressure,
        y: Quantity::Height,
        content: Content::Lines(
            MODEL_FIELDS
                .iter()
                .map(|&(b, name)| Curve {
                    label: name.to_string(),
                    scene: SceneRef::with(
                        "fig19_base.json",
                        Variation {
                            model: Some(model),
                            fibre: Some(fibre),
                            applied_field: Some(b),
                            equilibrium_only: true,
                            ..Variation::default()
                        },
                    ),
                    series: Series::PressureSweep {
                        y: Quantity::Height,
                        pressures,
                    },
                })
                .collect(),
        ),
    }
}
