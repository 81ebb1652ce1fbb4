//! Kinds that produce meshes: `Import` from OBJ/OFF files, the analytic generators, and
//! `Refine`. Every one outputs a validated [`SdqMesh`] (type `Mesh`); `save` writes OBJ.

use std::fmt::Write as _;
use std::path::Path;

use shellflow_engine::{
    Data, FnKind, KindSpec, NodeError, ParamProblem, ParamSpec, ParamType, Params, PathRole, Registry, RunContext,
    Value,
};

use super::{get, refused, value};
use crate::generate::{self, GenerateError, HeightShape};
use crate::mesh::{self, BuildOptions, ImportOptions, MeshFormat, RawMesh, SdqMesh, UChoice};

impl Data for SdqMesh {
    const TYPE: &'static str = "Mesh";
}

const U_CHOICES: &[&str] = &["First", "Second"];

fn u_param() -> ParamSpec {
    ParamSpec::choice(
        "u",
        U_CHOICES,
        "First",
        "which colour family is U: First = the family of the first edge of each component's first face",
    )
}

fn u_choice(ctx: &RunContext<'_>) -> UChoice {
    match ctx.params.text("u") {
        "Second" => UChoice::Second,
        _ => UChoice::First,
    }
}

/// A mesh as OBJ text: vertices in model numbering, quads 1-based.
pub fn mesh_to_obj(mesh: &SdqMesh) -> String {
    let mut out = String::with_capacity(mesh.positions.len() * 40 + mesh.faces.len() * 24);
    let _ = writeln!(out, "# shellflow SDQ mesh: {} vertices, {} quads", mesh.positions.len(), mesh.faces.len());
    for p in &mesh.positions {
        let _ = writeln!(out, "v {} {} {}", p.x, p.y, p.z);
    }
    for f in &mesh.faces {
        let _ = writeln!(out, "f {} {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1, f[3] + 1);
    }
    out
}

fn save_mesh(value: &Value, _path: &Path) -> Result<Vec<u8>, NodeError> {
    Ok(mesh_to_obj(get::<SdqMesh>(value)?).into_bytes())
}

fn build(ctx: &RunContext<'_>, raw: Result<RawMesh, GenerateError>) -> Result<Value, NodeError> {
    let raw = raw.map_err(|e| NodeError::new(e.to_string()))?;
    let mesh = SdqMesh::build(raw, &BuildOptions { u: u_choice(ctx) })
        .map_err(|e| NodeError::new(format!("the generated surface is not an SDQ mesh: {e}")))?;
    value(mesh)
}

fn count(params: &Params, name: &str) -> u32 {
    params.i64(name).clamp(0, u32::MAX as i64) as u32
}

/// A generator's refusal, pointing at the parameter it names (`too_large` for a mesh with too
/// many faces).
fn generator_refused(error: GenerateError, too_large: &str) -> ParamProblem {
    match &error {
        GenerateError::InvalidParameter { parameter, .. } => refused(parameter, &error),
        _ => refused(too_large, &error),
    }
}

fn import(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let file = ctx.file("path")?;
    let format = MeshFormat::from_path(&file.path).unwrap_or_else(|| MeshFormat::sniff(&file.bytes));
    let options = ImportOptions {
        scale: ctx.params.f64("scale"),
        fit_mm: ctx.params.opt_f64("fit_mm"),
        weld: ctx.params.f64("weld"),
        u: u_choice(ctx),
    };
    let imported = mesh::import_with_notes(&file.bytes, format, &options)
        .map_err(|e| NodeError::new(format!("{}: {e}", file.written)))?;
    for note in &imported.notes {
        ctx.note(format!("{}: {note}", file.written));
    }
    value(imported.mesh)
}

fn refine(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let input = ctx.input::<SdqMesh>(0)?;
    let times = ctx.params.i64("times");
    if times == 0 {
        return value((*input).clone());
    }
    let mut raw =
        RawMesh { positions: input.positions.clone(), faces: input.faces.iter().map(|f| f.to_vec()).collect() };
    for _ in 0..times {
        raw = generate::refine(&raw).map_err(|e| NodeError::new(e.to_string()))?;
    }
    let mesh = SdqMesh::build(raw, &BuildOptions { u: input.u })
        .map_err(|e| NodeError::new(format!("refinement broke the mesh (a bug): {e}")))?;
    value(mesh)
}

fn mesh_kind(spec: KindSpec, run: shellflow_engine::kind::RunFn) -> FnKind {
    FnKind::new(spec, run).with_save(save_mesh)
}

pub fn register(registry: &mut Registry) {
    let count_in = |name, min: u32, max: u32, default, doc| {
        ParamSpec::int(name, ParamType::Int { min: min as i64, max: max as i64 }, default, doc)
    };
    let faces = "at most 2^25 faces in all";
    registry.register(mesh_kind(
        KindSpec::new::<SdqMesh>("Import", 1, "Read an SDQ quad mesh from an OBJ or OFF file and check it.")
            .param(ParamSpec::required("path", ParamType::Path(PathRole::Read), "the mesh file (.obj or .off)"))
            .param(ParamSpec::float("scale", ParamType::POSITIVE, 1.0, "multiplies coordinates into millimetres"))
            .param(ParamSpec::optional(
                "fit_mm",
                ParamType::POSITIVE,
                "scale so the largest bounding-box extent is this long (instead of `scale`)",
            ))
            .param(ParamSpec::float(
                "weld",
                ParamType::NON_NEGATIVE,
                mesh::DEFAULT_WELD,
                "weld duplicate vertices closer than this fraction of the bounding-box diagonal (0: off)",
            ))
            .param(u_param()),
        import,
    ));
    registry.register(mesh_kind(
        KindSpec::new::<SdqMesh>(
            "Enneper",
            1,
            "Generalized Enneper minimal surface along its curvature lines: order 2 has one D6, order 3 one D8.",
        )
        .param(count_in("order", 1, generate::ENNEPER_MAX_ORDER, 2, "n in g = z^n"))
        .param(ParamSpec::float("size_mm", ParamType::POSITIVE, 300.0, "largest bounding-box extent"))
        .param(count_in(
            "resolution",
            1,
            generate::ENNEPER_MAX_RESOLUTION,
            8,
            "quads along each side of the 2n+2 sectors",
        ))
        .param(u_param())
        .check(faces, |p| {
            generate::check_enneper(
                count(p, "order"),
                p.f64("size_mm"),
                count(p, "resolution"),
                generate::ENNEPER_DEFAULT_RADIUS,
            )
            .map_err(|e| generator_refused(e, "resolution"))
        }),
        |ctx| {
            let p = ctx.params;
            build(ctx, generate::enneper(count(p, "order"), p.f64("size_mm"), count(p, "resolution")))
        },
    ));
    registry.register(mesh_kind(
        KindSpec::new::<SdqMesh>(
            "EllipsoidUmbilic",
            1,
            "A triaxial ellipsoid patch around an umbilic, in curvature-line coordinates: one D2.",
        )
        .param(ParamSpec::vec3_in("semi_axes", ParamType::POSITIVE_VEC3, [3.0, 2.0, 1.0], "semi-axes A > B > C"))
        .param(ParamSpec::float("extent", ParamType::Float { min: 1e-3, max: 1.0 }, 0.8, "patch size (1: a quarter)"))
        .param(count_in("resolution", 1, generate::ELLIPSOID_MAX_RESOLUTION, 8, "quads along each direction"))
        .param(ParamSpec::float("size_mm", ParamType::POSITIVE, 300.0, "largest bounding-box extent"))
        .param(u_param())
        .check("semi_axes strictly decreasing (A > B > C)", |p| {
            generate::check_ellipsoid_umbilic(
                p.vec3("semi_axes"),
                p.f64("extent"),
                count(p, "resolution"),
                p.f64("size_mm"),
            )
            .map_err(|e| generator_refused(e, "resolution"))
        }),
        |ctx| {
            let p = ctx.params;
            build(
                ctx,
                generate::ellipsoid_umbilic(
                    p.vec3("semi_axes"),
                    p.f64("extent"),
                    count(p, "resolution"),
                    p.f64("size_mm"),
                ),
            )
        },
    ));
    registry.register(mesh_kind(
        KindSpec::new::<SdqMesh>("Catenoid", 1, "A catenoid tube meshed by meridians and parallels.")
            .param(ParamSpec::float("waist_radius_mm", ParamType::POSITIVE, 60.0, "radius at the neck"))
            .param(ParamSpec::float("height_mm", ParamType::POSITIVE, 200.0, "height along z"))
            .param(count_in("segments_around", 3, generate::MAX_SEGMENTS, 32, "quads around"))
            .param(count_in("segments_along", 1, generate::MAX_SEGMENTS, 16, "quads along"))
            .param(u_param())
            .check("height_mm at most 40 × waist_radius_mm; at most 2^25 faces", |p| {
                let (around, along) = (count(p, "segments_around"), count(p, "segments_along"));
                generate::check_catenoid(p.f64("waist_radius_mm"), p.f64("height_mm"), around, along)
                    .map_err(|e| generator_refused(e, "segments_along"))
            }),
        |ctx| {
            let p = ctx.params;
            let (around, along) = (count(p, "segments_around"), count(p, "segments_along"));
            build(ctx, generate::catenoid(p.f64("waist_radius_mm"), p.f64("height_mm"), around, along))
        },
    ));
    registry.register(mesh_kind(
        KindSpec::new::<SdqMesh>("Torus", 1, "A torus (genus 1, closed) meshed by meridians and parallels.")
            .param(ParamSpec::float("major_radius_mm", ParamType::POSITIVE, 150.0, "radius of the core circle"))
            .param(ParamSpec::float("minor_radius_mm", ParamType::POSITIVE, 50.0, "radius of the tube"))
            .param(count_in("segments_major", 3, generate::MAX_SEGMENTS, 48, "quads around the axis"))
            .param(count_in("segments_minor", 3, generate::MAX_SEGMENTS, 16, "quads around the tube"))
            .param(u_param())
            .check("minor_radius_mm less than major_radius_mm; at most 2^25 faces", |p| {
                let (major, minor) = (count(p, "segments_major"), count(p, "segments_minor"));
                generate::check_torus(p.f64("major_radius_mm"), p.f64("minor_radius_mm"), major, minor)
                    .map_err(|e| generator_refused(e, "segments_minor"))
            }),
        |ctx| {
            let p = ctx.params;
            let (major, minor) = (count(p, "segments_major"), count(p, "segments_minor"));
            build(ctx, generate::torus(p.f64("major_radius_mm"), p.f64("minor_radius_mm"), major, minor))
        },
    ));
    registry.register(mesh_kind(
        KindSpec::new::<SdqMesh>("Cylinder", 1, "A cylinder segment about x swept through sweep_deg (180: a vault).")
            .param(ParamSpec::float("radius_mm", ParamType::POSITIVE, 150.0, "radius"))
            .param(ParamSpec::float("length_mm", ParamType::POSITIVE, 300.0, "length along x"))
            .param(ParamSpec::float("sweep_deg", ParamType::Float { min: 1e-6, max: 360.0 }, 180.0, "angle swept"))
            .param(count_in("segments_around", 1, generate::MAX_SEGMENTS, 24, "quads around"))
            .param(count_in("segments_along", 1, generate::MAX_SEGMENTS, 24, "quads along"))
            .param(u_param())
            .check("segments_around at least 3 for a full turn; at most 2^25 faces", |p| {
                let (around, along) = (count(p, "segments_around"), count(p, "segments_along"));
                generate::check_cylinder(p.f64("radius_mm"), p.f64("length_mm"), p.f64("sweep_deg"), around, along)
                    .map_err(|e| generator_refused(e, "segments_along"))
            }),
        |ctx| {
            let p = ctx.params;
            let (around, along) = (count(p, "segments_around"), count(p, "segments_along"));
            build(ctx, generate::cylinder(p.f64("radius_mm"), p.f64("length_mm"), p.f64("sweep_deg"), around, along))
        },
    ));
    registry.register(mesh_kind(
        KindSpec::new::<SdqMesh>("HeightField", 1, "A regular grid z = f(x, y) of a named shape.")
            .param(ParamSpec::choice("shape", &["Flat", "Saddle", "Dome", "Wave"], "Saddle", "the surface shape"))
            .param(count_in("nx", 1, generate::HEIGHT_FIELD_MAX_QUADS, 20, "quads along x"))
            .param(count_in("ny", 1, generate::HEIGHT_FIELD_MAX_QUADS, 20, "quads along y"))
            .param(ParamSpec::float("size_mm", ParamType::POSITIVE, 300.0, "side of the square"))
            .param(ParamSpec::float("height_mm", ParamType::NON_NEGATIVE, 60.0, "height of the shape"))
            .param(u_param())
            .check(faces, |p| {
                generate::check_height_field(count(p, "nx"), count(p, "ny"), p.f64("size_mm"), p.f64("height_mm"))
                    .map_err(|e| generator_refused(e, "ny"))
            }),
        |ctx| {
            let shape: HeightShape =
                ctx.params.text("shape").parse().map_err(|e: GenerateError| NodeError::new(e.to_string()))?;
            build(
                ctx,
                generate::height_field(
                    shape,
                    count(ctx.params, "nx"),
                    count(ctx.params, "ny"),
                    ctx.params.f64("size_mm"),
                    ctx.params.f64("height_mm"),
                ),
            )
        },
    ));
    registry.register(mesh_kind(
        KindSpec::new::<SdqMesh>("Refine", 1, "Split every quad into four (`times` times); an SDQ mesh stays SDQ.")
            .input("mesh", "Mesh", "the mesh to refine")
            .param(ParamSpec::int("times", ParamType::Int { min: 0, max: 8 }, 1, "how many 1→4 subdivisions")),
        refine,
    ));
}
