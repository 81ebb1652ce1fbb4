//! Kinds of the fabrication stages: `Paths`, `Offset`, `Tolerance`, `Orient`, `Support`, `Ribs`.
//! Each wraps one function of [`crate::fab`] and outputs that stage's type; the port types
//! enforce the order of the chain. `save` writes a JSON summary of the pieces (per piece: side,
//! paths, length, time, support share, extent, checks).

use std::path::Path;

use shellflow_engine::{
    Data, Default as ParamDefault, FnKind, KindSpec, NodeError, ParamProblem, ParamSpec, ParamType, Params, Registry,
    RunContext, Value,
};

use super::{get, refused, value};
use crate::fab::{
    self, FabricatedPieces, OffsetOptions, OrientOptions, OrientedPieces, PathOptions, PathSet, PieceStage, RibOptions,
    Shells, SupportOptions, SupportedPieces, ToleranceOptions, UWall,
};
use crate::mesh::Family;
use crate::partition::Partition;

impl Data for PathSet {
    const TYPE: &'static str = "Paths";
}
impl Data for Shells {
    const TYPE: &'static str = "Shells";
}
impl Data for OrientedPieces {
    const TYPE: &'static str = "OrientedPieces";
}
impl Data for SupportedPieces {
    const TYPE: &'static str = "SupportedPieces";
}
impl Data for FabricatedPieces {
    const TYPE: &'static str = "Pieces";
}

const SIDES: &[&str] = &["U", "V"];

/// The narrowest bead a nozzle lays, mm: no layer width, nozzle or hatch spacing below it is a
/// print (and a smaller one would multiply the moves without bound).
pub const MIN_BEAD_MM: f64 = 0.2;
/// The thinnest layer a printer lays, mm.
pub const MIN_LAYER_MM: f64 = 0.05;
/// A length of at least [`MIN_BEAD_MM`].
const BEAD: ParamType = ParamType::Float { min: MIN_BEAD_MM, max: f64::INFINITY };
/// A layer height of at least [`MIN_LAYER_MM`].
const LAYER: ParamType = ParamType::Float { min: MIN_LAYER_MM, max: f64::INFINITY };

fn side(ctx: &RunContext<'_>, name: &str) -> Family {
    if ctx.params.text(name) == "U" {
        Family::U
    } else {
        Family::V
    }
}

fn fab_error(e: fab::FabError) -> NodeError {
    NodeError::new(e.to_string())
}

/// A stage's refusal of its options, pointing at the parameter it names.
fn fab_refused(e: fab::FabError) -> ParamProblem {
    match &e {
        fab::FabError::InvalidParameter { parameter, .. } => refused(parameter, &e),
        _ => refused("", &e),
    }
}

fn summary_json(stage: &impl PieceStage) -> Result<Vec<u8>, NodeError> {
    let summary = fab::summary::fab_summary(stage);
    let failures: Vec<serde_json::Value> = fab::checks::failures(stage)
        .into_iter()
        .map(|(piece, why)| serde_json::json!({"piece": piece, "problem": why}))
        .collect();
    let doc = serde_json::json!({"format": "shellflow.pieces/1", "summary": summary, "check_failures": failures});
    serde_json::to_vec_pretty(&doc).map_err(|e| NodeError::new(e.to_string()))
}

macro_rules! saver {
    ($name:ident, $ty:ty) => {
        fn $name(value: &Value, _path: &Path) -> Result<Vec<u8>, NodeError> {
            summary_json(get::<$ty>(value)?)
        }
    };
}
saver!(save_paths, PathSet);
saver!(save_shells, Shells);
saver!(save_oriented, OrientedPieces);
saver!(save_supported, SupportedPieces);
saver!(save_pieces, FabricatedPieces);

fn opt_positive(name: &'static str, doc: &'static str) -> ParamSpec {
    ParamSpec { name, ty: ParamType::POSITIVE, default: ParamDefault::Optional, doc }
}

fn path_options(params: &Params) -> PathOptions {
    PathOptions {
        layer_height_mm: params.f64("layer_height_mm"),
        min_layer_height_mm: params.opt_f64("min_layer_height_mm"),
        max_layer_height_mm: params.opt_f64("max_layer_height_mm"),
        width_mm: params.f64("width_mm"),
        speed_mm_s: params.f64("speed_mm_s"),
        mode: if params.text("mode") == "Uniform" { fab::PathMode::Uniform } else { fab::PathMode::Adaptive },
    }
}

fn run_paths(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let partition = ctx.input::<Partition>(0)?;
    let layout = fab::Layout::from_partition(&partition);
    value(fab::paths(&layout, &path_options(ctx.params)).map_err(fab_error)?)
}

fn offset_options(params: &Params) -> OffsetOptions {
    OffsetOptions {
        nozzle_mm: params.f64("nozzle_mm"),
        thickness_mm: params.opt_f64("thickness_mm"),
        offset_mm: params.opt_f64("offset_mm"),
        u_wall: if params.text("u_wall") == "Back" { UWall::Back } else { UWall::Front },
    }
}

fn run_offset(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let paths = ctx.input::<PathSet>(0)?;
    value(fab::offset(&paths, &offset_options(ctx.params)).map_err(fab_error)?)
}

fn run_tolerance(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let shells = ctx.input::<Shells>(0)?;
    value(fab::tolerance(&shells, &ToleranceOptions { side: side(ctx, "side") }).map_err(fab_error)?)
}

fn support_options(params: &Params) -> SupportOptions {
    SupportOptions {
        speed_mm_s: params.f64("speed_mm_s"),
        layer_height_mm: params.f64("layer_height_mm"),
        hatch_spacing_mm: params.f64("hatch_spacing_mm"),
        clearance_mm: params.f64("clearance_mm"),
        ..SupportOptions::default()
    }
}

fn orient_options(params: &Params) -> OrientOptions {
    OrientOptions {
        box_mm: params.vec3("box_mm"),
        spin_to_principal_axis: params.bool("spin_to_principal_axis"),
        ..OrientOptions::default()
    }
}

fn run_orient(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let shells = ctx.input::<Shells>(0)?;
    value(fab::orient(&shells, &orient_options(ctx.params)).map_err(fab_error)?)
}

fn run_support(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let pieces = ctx.input::<OrientedPieces>(0)?;
    let opts = support_options(ctx.params);
    let bead = pieces.params.paths.width_mm;
    if opts.hatch_spacing_mm < bead {
        return Err(NodeError::new(format!(
            "`hatch_spacing_mm` = {} is below the bead width these pieces are printed with, {bead} mm (the nozzle): the scaffolding's beads would overlap, which is not a print",
            opts.hatch_spacing_mm
        )));
    }
    value(fab::support(&pieces, &opts).map_err(fab_error)?)
}

fn run_ribs(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let pieces = ctx.input::<SupportedPieces>(0)?;
    let opts = RibOptions {
        every: ctx.params.i64("every") as u32,
        interrupted_side: side(ctx, "interrupted_side"),
        gap_mm: ctx.params.f64("gap_mm"),
        screw_diameter_mm: ctx.params.f64("screw_diameter_mm"),
    };
    value(fab::ribs(&pieces, &opts).map_err(fab_error)?)
}

/// What `shellflow nodes` says of [`fab::MAX_SUPPORT_POINTS`].
const SUPPORT_LIMIT: &str =
    "at most 2,000,000 support points (moves) per piece; past it the node fails naming the piece";

pub fn register(registry: &mut Registry) {
    let paths = PathOptions::default();
    registry.register(
        FnKind::new(
            KindSpec::new::<PathSet>(
                "Paths",
                1,
                "Subdivide every strip into print paths (position, print direction T, layer height, width, flow), every layer height within the bounds.",
            )
            .input("partition", "Partition", "the partitioned mesh")
            .param(ParamSpec::float("layer_height_mm", LAYER, paths.layer_height_mm, "target layer height"))
            .param(opt_positive("min_layer_height_mm", "lowest layer height allowed (default half the target)"))
            .param(opt_positive("max_layer_height_mm", "highest layer height allowed (default the layer width)"))
            .param(ParamSpec::choice(
                "mode",
                &["Adaptive", "Uniform"],
                "Adaptive",
                "Adaptive: layers per rung, partial paths where a strip widens or narrows; Uniform: the paper's N paths per strip",
            ))
            .param(ParamSpec::float("width_mm", BEAD, paths.width_mm, "layer width before Offset"))
            .param(ParamSpec::float("speed_mm_s", ParamType::POSITIVE, paths.speed_mm_s, "tool speed on the piece"))
            .check("min_layer_height_mm ≤ layer_height_mm ≤ max_layer_height_mm", |p| {
                path_options(p).validate().map_err(fab_refused)
            }),
            run_paths,
        )
        .with_save(save_paths),
    );
    let offset = OffsetOptions::default();
    registry.register(
        FnKind::new(
            KindSpec::new::<Shells>(
                "Offset",
                1,
                "Move each side's paths onto its wall: ±(t/2 − 0.5n) along the quad normals.",
            )
            .input("paths", "Paths", "the print paths on the mid surface")
            .param(ParamSpec::float("nozzle_mm", BEAD, offset.nozzle_mm, "nozzle diameter n"))
            .param(opt_positive("thickness_mm", "total shell thickness t (default 4n)"))
            .param(opt_positive("offset_mm", "each wall's distance from the mid surface (default t/2 − 0.5n)"))
            .param(ParamSpec::choice(
                "u_wall",
                &["Front", "Back"],
                "Front",
                "which side of the surface the U wall is on",
            ))
            .check("thickness_mm at least 2 × nozzle_mm; offset_mm > 0", |p| {
                offset_options(p).validate().map_err(fab_refused)
            }),
            run_offset,
        )
        .with_save(save_shells),
    );
    registry.register(
        FnKind::new(
            KindSpec::new::<Shells>(
                "Tolerance",
                1,
                "On one side, remove one strip along every boundary between two patches, for assembly.",
            )
            .input("shells", "Shells", "the offset walls")
            .param(ParamSpec::choice("side", SIDES, "V", "the side that gets the gaps")),
            run_tolerance,
        )
        .with_save(save_shells),
    );
    let orient = OrientOptions::default();
    let support = SupportOptions::default();
    registry.register(
        FnKind::new(
            KindSpec::new::<OrientedPieces>(
                "Orient",
                1,
                "Rotate each piece so its print axis (recorded by AngleCut's tilt cut) points up, first strip at the bottom, onto the build plate; check the box and the tilt.",
            )
            .input("shells", "Shells", "the walls")
            .param(ParamSpec::vec3_in("box_mm", ParamType::POSITIVE_VEC3, orient.box_mm, "the robot's reachable box"))
            .param(ParamSpec::bool(
                "spin_to_principal_axis",
                orient.spin_to_principal_axis,
                "also turn each piece about z so its longest horizontal extent lies along x",
            ))
            .check("the orientation's options together", |p| orient_options(p).validate().map_err(fab_refused)),
            run_orient,
        )
        .with_save(save_oriented),
    );
    registry.register(
        FnKind::new(
            KindSpec::new::<SupportedPieces>(
                "Support",
                1,
                "Add the sacrificial base: a platform of layered offsets of the first path on a hatched scaffolding.",
            )
            .input("pieces", "OrientedPieces", "the oriented pieces")
            .param(ParamSpec::float("speed_mm_s", ParamType::POSITIVE, support.speed_mm_s, "tool speed on support"))
            .param(ParamSpec::float("layer_height_mm", LAYER, support.layer_height_mm, "support layer height"))
            .param(ParamSpec::float(
                "hatch_spacing_mm",
                BEAD,
                support.hatch_spacing_mm,
                "spacing of the scaffolding hatch (when it runs: at least the pieces' bead width)",
            ))
            .param(ParamSpec::float(
                "clearance_mm",
                ParamType::NON_NEGATIVE,
                support.clearance_mm,
                "least height of the piece above the plate",
            ))
            .check("layer_height_mm within the support's layer-height bounds", |p| {
                support_options(p).validate().map_err(fab_refused)
            })
            .limit(SUPPORT_LIMIT),
            run_support,
        )
        .with_save(save_supported),
    );
    let ribs = RibOptions::default();
    registry.register(
        FnKind::new(
            KindSpec::new::<FabricatedPieces>(
                "Ribs",
                1,
                "Ribs every `every` strips in the hollow between the walls, interrupted on one side where the other's cross; screw points.",
            )
            .input("pieces", "SupportedPieces", "the supported pieces")
            .param(ParamSpec::int("every", ParamType::POSITIVE_INT, ribs.every as i64, "strips between ribs"))
            .param(ParamSpec::choice(
                "interrupted_side",
                SIDES,
                ribs.interrupted_side.name(),
                "the side whose ribs stop where the other side's cross",
            ))
            .param(ParamSpec::float("gap_mm", ParamType::NON_NEGATIVE, ribs.gap_mm, "tolerance gap at rib crossings"))
            .param(ParamSpec::float(
                "screw_diameter_mm",
                ParamType::Float { min: 0.5, max: 20.0 },
                ribs.screw_diameter_mm,
                "the screws' diameter: each screw point has a ring of it inside both pieces' walls",
            )),
            run_ribs,
        )
        .with_save(save_pieces)
        .with_summary(crate::stats::summary),
    );
}
