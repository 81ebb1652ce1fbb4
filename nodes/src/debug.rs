//! Small node kinds for exercising the engine: numbers, arithmetic, sleeping, failing and
//! panicking on purpose, and reading a number from a file.
//!
//! They are real kinds (listed by `shellflow nodes`, usable in any graph), so engine behaviour
//! (what reruns, what is cached, what runs in parallel, how failures spread) can be shown from
//! the command line and tested end to end without geometry.

use std::time::Duration;

use serde::{Deserialize, Serialize};
use shellflow_engine::{Data, KindSpec, NodeError, NodeKind, ParamSpec, ParamType, Registry, RunContext, Value};

/// A number flowing between debug nodes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Number(pub f64);

impl Data for Number {
    const TYPE: &'static str = "Number";
}

fn number(value: f64) -> Result<Value, NodeError> {
    Value::new(Number(value)).map_err(NodeError::new)
}

fn save_number(value: &Value) -> Result<Vec<u8>, NodeError> {
    let n = value.get::<Number>().ok_or_else(|| NodeError::new("not a Number"))?;
    Ok(format!("{}\n", n.0).into_bytes())
}

macro_rules! debug_kind {
    ($name:ident, $spec:expr, |$ctx:ident| $body:expr) => {
        pub struct $name {
            spec: KindSpec,
        }
        impl Default for $name {
            fn default() -> Self {
                $name { spec: $spec }
            }
        }
        impl NodeKind for $name {
            fn spec(&self) -> &KindSpec {
                &self.spec
            }
            fn run(&self, $ctx: &RunContext<'_>) -> Result<Value, NodeError> {
                $body
            }
            fn save(&self, value: &Value, _path: &std::path::Path) -> Result<Vec<u8>, NodeError> {
                save_number(value)
            }
        }
    };
}

debug_kind!(
    Constant,
    KindSpec::new::<Number>("Constant", 1, "A number given as a parameter.").param(ParamSpec::float(
        "value",
        ParamType::FLOAT,
        0.0,
        "the number"
    )),
    |ctx| number(ctx.params.f64("value"))
);

debug_kind!(
    Add,
    KindSpec::new::<Number>("Add", 1, "The sum of two numbers.").input("a", "Number", "first term").input(
        "b",
        "Number",
        "second term"
    ),
    |ctx| number(ctx.input::<Number>(0)?.0 + ctx.input::<Number>(1)?.0)
);

debug_kind!(
    Multiply,
    KindSpec::new::<Number>("Multiply", 1, "A number times a factor.")
        .input("x", "Number", "the number")
        .param(ParamSpec::float("factor", ParamType::FLOAT, 1.0, "the factor")),
    |ctx| number(ctx.input::<Number>(0)?.0 * ctx.params.f64("factor"))
);

debug_kind!(
    Round,
    KindSpec::new::<Number>("Round", 1, "A number rounded to `digits` decimals (often unchanged by small edits).")
        .input("x", "Number", "the number")
        .param(ParamSpec::int("digits", ParamType::Int { min: 0, max: 12 }, 0, "decimals to keep")),
    |ctx| {
        let scale = 10f64.powi(ctx.params.i64("digits") as i32);
        number((ctx.input::<Number>(0)?.0 * scale).round() / scale)
    }
);

debug_kind!(
    Sleep,
    KindSpec::new::<Number>("Sleep", 1, "Passes a number on after sleeping `ms` milliseconds (a slow node).")
        .input("x", "Number", "the number")
        .param(ParamSpec::int("ms", ParamType::NATURAL, 100, "how long to sleep")),
    |ctx| {
        std::thread::sleep(Duration::from_millis(ctx.params.i64("ms") as u64));
        number(ctx.input::<Number>(0)?.0)
    }
);

debug_kind!(
    Fail,
    KindSpec::new::<Number>("Fail", 1, "Always fails with `message` (for testing error handling).")
        .input("x", "Number", "ignored")
        .param(ParamSpec::text("message", "failed on purpose", "the error message")),
    |ctx| {
        ctx.input::<Number>(0)?;
        Err(NodeError::new(ctx.params.text("message")))
    }
);

debug_kind!(
    Panic,
    KindSpec::new::<Number>("Panic", 1, "Always panics with `message` (for testing panic isolation).")
        .input("x", "Number", "ignored")
        .param(ParamSpec::text("message", "panicked on purpose", "the panic message")),
    |ctx| {
        ctx.input::<Number>(0)?;
        panic!("{}", ctx.params.text("message"))
    }
);

debug_kind!(
    ReadNumber,
    KindSpec::new::<Number>("ReadNumber", 1, "A number read from a text file (hashed by content).").param(
        ParamSpec::required("path", ParamType::Path(shellflow_engine::PathRole::Read), "the file holding the number")
    ),
    |ctx| {
        let file = ctx.file("path")?;
        let text = String::from_utf8_lossy(&file.bytes);
        let value = text.trim().parse::<f64>().map_err(|err| {
            NodeError::new(format!("{}: expected a number, found {:?}: {err}", file.path.display(), text.trim()))
        })?;
        number(value)
    }
);

/// Registers every debug kind.
pub fn register(registry: &mut Registry) {
    registry
        .register(Constant::default())
        .register(Add::default())
        .register(Multiply::default())
        .register(Round::default())
        .register(Sleep::default())
        .register(Fail::default())
        .register(Panic::default())
        .register(ReadNumber::default());
}
