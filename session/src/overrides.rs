//! Parameter overrides given as data (from Python: `set={"angle.gamma_deg": 60}`), written as
//! the RON text of a `--set NODE.PARAM=VALUE`, so they are parsed and checked by the one rule
//! the command line uses (`shellflow_engine::load`), with the same messages.

use shellflow_engine::Override;

/// A parameter value as data.
#[derive(Clone, Debug, PartialEq)]
pub enum SetValue {
    /// An optional parameter left out: `None`.
    Absent,
    Bool(bool),
    Int(i64),
    Float(f64),
    /// Text: a RON string (also for a choice such as `side: "V"`, which RON accepts quoted).
    Text(String),
    /// A tuple such as a `Vec3`: `(x, y, z)`.
    Tuple(Vec<SetValue>),
}

impl SetValue {
    /// The value in RON syntax.
    pub fn to_ron(&self) -> String {
        match self {
            SetValue::Absent => "None".into(),
            SetValue::Bool(b) => b.to_string(),
            SetValue::Int(i) => i.to_string(),
            SetValue::Float(x) => ron::to_string(x).unwrap_or_else(|_| x.to_string()),
            SetValue::Text(t) => ron::to_string(t).unwrap_or_else(|_| format!("{t:?}")),
            SetValue::Tuple(items) => {
                format!("({})", items.iter().map(SetValue::to_ron).collect::<Vec<_>>().join(", "))
            }
        }
    }
}

/// The override of `target` (`NODE.PARAM`) by `value`, with the command line's message when
/// `target` is not of that form.
pub fn override_of(target: &str, value: &SetValue) -> Result<Override, String> {
    Override::parse(&format!("{target}={}", value.to_ron()))
}

/// A `--set` list for comparing: `NODE.PARAM=V1,V2,…`.
pub fn set_list(target: &str, values: &[SetValue]) -> String {
    format!("{target}={}", values.iter().map(SetValue::to_ron).collect::<Vec<_>>().join(","))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::variant_grid;

    #[test]
    fn values_are_written_in_ron() {
        assert_eq!(SetValue::Int(60).to_ron(), "60");
        assert_eq!(SetValue::Float(60.0).to_ron(), "60.0");
        assert_eq!(SetValue::Float(0.1).to_ron(), "0.1");
        assert_eq!(SetValue::Bool(false).to_ron(), "false");
        assert_eq!(SetValue::Absent.to_ron(), "None");
        assert_eq!(SetValue::Text("out/a \"b\".obj".into()).to_ron(), r#""out/a \"b\".obj""#);
        let v = SetValue::Tuple(vec![SetValue::Float(0.65), SetValue::Int(0), SetValue::Float(0.9)]);
        assert_eq!(v.to_ron(), "(0.65, 0, 0.9)");
    }

    #[test]
    fn an_override_is_the_command_lines() {
        let o = override_of("angle.gamma_deg", &SetValue::Int(60)).unwrap();
        assert_eq!((o.node.as_str(), o.param.as_str(), o.value.as_str()), ("angle", "gamma_deg", "60"));
        assert_eq!(override_of("gamma", &SetValue::Int(60)).unwrap_err(), "`gamma` is not NODE.PARAM (no `.`)");
    }

    #[test]
    fn a_list_of_texts_and_tuples_splits_back_into_its_values() {
        let values = [SetValue::Text("a,b".into()), SetValue::Tuple(vec![SetValue::Int(1), SetValue::Int(2)])];
        let grid = variant_grid(&[set_list("n.p", &values)]).unwrap();
        let got: Vec<&str> = grid.iter().map(|c| c[0].value.as_str()).collect();
        assert_eq!(got, [r#""a,b""#, "(1, 2)"]);
    }
}
