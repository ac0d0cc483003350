//! Design files: TOML (or JSON, by extension `.json`) describing a model and what to do with it.
//!
//! ```toml
//! name = "two_dof"                 # optional
//! [model]
//! kind = "joints"                  # "matrices" | "joints" | "second_order"
//! d = [1.0, 1.0]                   # viscous damping per joint
//! b = [5.0, 5.0]                   # torque-to-acceleration gain per joint
//! state_order = "stacked"          # optional: "stacked" ([q; q̇], default) | "interleaved"
//! [discretize]
//! ts = 0.001
//! method = "zoh"                   # zoh | foh | tustin | euler | backward_euler; prewarp = rad/s
//! ```
//!
//! `kind = "matrices"` takes `A`, `B`, `C`, optional `D` (lists of rows) and `domain =
//! "continuous"` (default) or `"discrete"` with `ts`. `kind = "second_order"` takes `M0`, `D0`,
//! optional `K0` (rows) and optional `measured` (joint indices, default all) for
//! `M0 q̈ + D0 q̇ + K0 q = τ`, giving `A = [[0, I], [−M0⁻¹K0, −M0⁻¹D0]]`, `B = [[0], [M0⁻¹]]`,
//! `C = [I 0]` (measured rows). The `[observer]` and `[controller]` sections are kept as raw
//! values for the subcommands that read them. Unknown keys are errors naming the key.
//!
//! Every error names the file, the line (when it can be found) and the field, and the CLI exits
//! with status 2 on it.

use luenberger::discretize::{discretize, Method};
use luenberger::{ContinuousStateSpace, DMatrix, DVector, DiscreteStateSpace, StateOrder, StateSpace};
use serde::Deserialize;
use std::fmt;
use std::path::{Path, PathBuf};

/// A design-file problem: where it is and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct FileError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// The field at fault, dotted (e.g. `model.A`), when known.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.column {
                write!(f, ":{col}")?;
            }
        }
        write!(f, ": ")?;
        if let Some(field) = &self.field {
            write!(f, "field `{field}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for FileError {}

/// The whole design file.
#[derive(Debug, Clone)]
pub struct DesignFile {
    /// Optional name of the design.
    pub name: Option<String>,
    /// The model section.
    pub model: ModelSpec,
    /// Optional discretization settings.
    pub discretize: Option<DiscretizeSpec>,
    /// The `[observer]` section, read by `design`.
    pub observer: Option<ObserverSpec>,
    /// The `[controller]` section, read by `design`.
    pub controller: Option<ControllerSpec>,
    /// `[kalman]` section (noise model), read by `design` and `tune` (commands/tune.rs).
    pub kalman: Option<toml::Value>,
    /// `[lqr]` section (weights), read by `design` and `tune` (commands/tune.rs).
    pub lqr: Option<toml::Value>,
    /// `[tune]` section (sweep settings), read by `tune` (commands/tune.rs).
    pub tune: Option<toml::Value>,
    /// Deployment section (saturation, measurement checks), read by `generate` and `demo`.
    pub deploy: Option<toml::Value>,
    /// Simulation section, read by `simulate` (parsed in `commands/simulate.rs`).
    pub simulate: Option<toml::Value>,
    /// Where the file was read from.
    pub source: PathBuf,
    /// The file's text, for locating fields in later errors.
    pub text: String,
}

/// The file with the model section of one known kind. Deserializing the whole file into this
/// (rather than into an internally tagged enum, which buffers the section and loses positions)
/// keeps the line and column of every error.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Typed<S> {
    #[serde(default)]
    name: Option<String>,
    model: S,
    #[serde(default)]
    discretize: Option<DiscretizeSpec>,
    #[serde(default)]
    observer: Option<ObserverSpec>,
    #[serde(default)]
    controller: Option<ControllerSpec>,
    #[serde(default)]
    kalman: Option<toml::Value>,
    #[serde(default)]
    lqr: Option<toml::Value>,
    #[serde(default)]
    tune: Option<toml::Value>,
    #[serde(default)]
    deploy: Option<toml::Value>,
    #[serde(default)]
    simulate: Option<toml::Value>,
}

/// The `[controller]` section (see `commands/design.rs` for its meaning). Typed here, so that every
/// error in it carries its line and column like the `[model]` section's.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Requested closed-loop poles.
    pub poles: Vec<PoleValue>,
    /// Placement method name, parsed by `PlacementMethod::from_str`.
    #[serde(default)]
    pub method: Option<Named<luenberger::PlacementMethod>>,
    /// `"continuous"` or `"discrete"`: the domain the poles are given in.
    #[serde(default)]
    pub poles_domain: Option<String>,
}

/// A name read from the file and parsed by the library's `FromStr` (the one parser the CLI and
/// Python share) while the file is deserialized, so an unknown name carries its line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Named<T>(pub T);

impl<'de, T: std::str::FromStr<Err = luenberger::Error>> Deserialize<'de> for Named<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        name.parse().map(Named).map_err(serde::de::Error::custom)
    }
}

/// The `[observer]` section (see `commands/design.rs`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverSpec {
    /// Explicit error-dynamics poles.
    #[serde(default)]
    pub poles: Option<Vec<PoleValue>>,
    /// Observer poles this many times faster than the controller's.
    #[serde(default)]
    pub speed_factor: Option<f64>,
    /// All poles at zero (discrete only).
    #[serde(default)]
    pub deadbeat: Option<bool>,
    /// `"predictor"` or `"current"` (`"filter"`), parsed by the library's `ObserverForm::from_str`.
    #[serde(default)]
    pub form: Option<Named<luenberger::ObserverForm>>,
    /// Placement method name, parsed by `PlacementMethod::from_str`.
    #[serde(default)]
    pub method: Option<Named<luenberger::PlacementMethod>>,
    /// `"continuous"` or `"discrete"`: the domain the poles are given in.
    #[serde(default)]
    pub poles_domain: Option<String>,
}

/// One pole in a design file: a real number, a string like `"-2+1j"`, or a pair `[re, im]`.
/// Non-finite values are refused while parsing, so the error carries the pole's line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoleValue(pub luenberger::Complex<f64>);

impl<'de> Deserialize<'de> for PoleValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        fn finite<E: serde::de::Error>(re: f64, im: f64) -> Result<PoleValue, E> {
            if re.is_finite() && im.is_finite() {
                Ok(PoleValue(luenberger::Complex::new(re, im)))
            } else {
                Err(E::custom(format!("a pole must be finite, got {re} + {im}j")))
            }
        }
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = PoleValue;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a pole: a number, a string like \"-2+1j\", or a pair [re, im]")
            }
            fn visit_f64<E: serde::de::Error>(self, x: f64) -> Result<PoleValue, E> {
                finite(x, 0.0)
            }
            fn visit_i64<E: serde::de::Error>(self, x: i64) -> Result<PoleValue, E> {
                finite(x as f64, 0.0)
            }
            fn visit_u64<E: serde::de::Error>(self, x: u64) -> Result<PoleValue, E> {
                finite(x as f64, 0.0)
            }
            fn visit_str<E: serde::de::Error>(self, t: &str) -> Result<PoleValue, E> {
                parse_complex(t).map(PoleValue).ok_or_else(|| {
                    E::custom(format!("cannot read \"{t}\" as a finite number like \"-2+1j\""))
                })
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<PoleValue, A::Error> {
                use serde::de::Error as _;
                let re: f64 =
                    seq.next_element()?.ok_or_else(|| A::Error::custom("a pair must be [re, im]"))?;
                let im: f64 =
                    seq.next_element()?.ok_or_else(|| A::Error::custom("a pair must be [re, im]"))?;
                if seq.next_element::<f64>()?.is_some() {
                    return Err(A::Error::custom("a pair must be [re, im], with two numbers"));
                }
                finite(re, im)
            }
        }
        d.deserialize_any(V)
    }
}

/// Only `model.kind`, read first to pick the section's type.
#[derive(Debug, Deserialize)]
struct KindOnly {
    model: KindField,
}

#[derive(Debug, Deserialize)]
struct KindField {
    kind: String,
}

/// The accepted values of `model.kind`.
pub const MODEL_KINDS: &str = "\"matrices\", \"joints\", \"second_order\", \"urdf\"";

/// The `[model]` section, by `kind`. A new kind adds a variant, a spec struct (with a `kind`
/// field, as below) and one arm in [`parse`] and [`DesignFile::model`].
#[derive(Debug, Clone)]
pub enum ModelSpec {
    /// Explicit state-space matrices.
    Matrices(MatricesSpec),
    /// Per-joint damped double integrators, positions measured (the lesson's sections 4 and 6).
    Joints(JointsSpec),
    /// `M0 q̈ + D0 q̇ + K0 q = τ` (the lesson's Problem 5).
    SecondOrder(SecondOrderSpec),
    /// A URDF robot linearized at an operating point (luenberger-robot).
    Urdf(UrdfSpec),
}

/// `kind = "urdf"`: a fixed-base robot from a URDF file, linearized exactly at `(q0, qd0, tau0)`.
///
/// ```toml
/// [model]
/// kind = "urdf"
/// path = "panda.urdf"              # relative to the design file
/// joints = ["panda_joint1", "panda_joint2"]   # optional, default every movable non-mimic joint
/// lock = { panda_finger_joint1 = 0.0 }        # optional, others at 0 clamped into limits
/// q0 = [0.0, -0.785]               # modelled joints in state (tree) order, or by name:
///                                  # q0 = { panda_joint2 = -0.785 } (unnamed joints 0)
/// qd0 = [0.0, 0.0]                 # optional, default zero
/// tau0 = [0.0, 1.2]                # optional, default gravity compensation g(q0)
/// measured = ["panda_joint1"]      # optional, default all modelled joints
/// gravity = [0.0, 0.0, -9.81]      # optional
/// mimic = "follow"                 # optional: "follow" (default) | "lock"
/// ```
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UrdfSpec {
    /// The section's `kind` (already dispatched on).
    #[allow(dead_code)]
    pub kind: String,
    /// URDF path, relative to the design file's directory.
    pub path: String,
    /// Joint positions of the modelled joints, in state order or by name.
    pub q0: JointValues,
    /// Joint velocities (default zero).
    #[serde(default)]
    pub qd0: Option<JointValues>,
    /// Joint forces (default gravity compensation).
    #[serde(default)]
    pub tau0: Option<JointValues>,
    /// Modelled joints by name.
    #[serde(default)]
    pub joints: Option<Vec<String>>,
    /// Locked joint positions by name.
    #[serde(default)]
    pub lock: Option<std::collections::BTreeMap<String, f64>>,
    /// Measured joints by name.
    #[serde(default)]
    pub measured: Option<Vec<String>>,
    /// Gravity vector (m/s²), default `[0, 0, -9.81]`.
    #[serde(default)]
    pub gravity: Option<Vec<f64>>,
    /// `"follow"` (default) or `"lock"` for mimic joints.
    #[serde(default)]
    pub mimic: Option<String>,
}

/// Joint-space values: a list in state order, or a table by joint name (unnamed joints 0).
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum JointValues {
    /// In state order.
    List(Vec<f64>),
    /// By joint name.
    Named(std::collections::BTreeMap<String, f64>),
}

impl JointValues {
    fn to_vector(
        &self,
        model: &luenberger_robot::Model,
        what: &str,
    ) -> Result<DVector<f64>, luenberger_robot::RobotError> {
        match self {
            JointValues::List(v) => Ok(DVector::from_vec(v.clone())),
            JointValues::Named(m) => {
                let pairs: Vec<(String, f64)> = m.iter().map(|(k, v)| (k.clone(), *v)).collect();
                model.named_vector(what, &pairs, Some(0.0))
            }
        }
    }
}

/// `kind = "matrices"`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatricesSpec {
    /// The section's `kind` (already dispatched on).
    #[allow(dead_code)]
    pub kind: String,
    /// State matrix rows.
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    /// Input matrix rows.
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
    /// Output matrix rows.
    #[serde(rename = "C")]
    pub c: Vec<Vec<f64>>,
    /// Feed-through rows (zero when absent).
    #[serde(rename = "D", default)]
    pub d: Option<Vec<Vec<f64>>>,
    /// `"continuous"` (default) or `"discrete"`.
    #[serde(default)]
    pub domain: Option<String>,
    /// Sample time of a discrete model.
    #[serde(default)]
    pub ts: Option<f64>,
}

/// `kind = "joints"`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointsSpec {
    /// The section's `kind` (already dispatched on).
    #[allow(dead_code)]
    pub kind: String,
    /// Viscous damping per joint (1/s).
    pub d: Vec<f64>,
    /// Torque-to-acceleration gain per joint.
    pub b: Vec<f64>,
    /// `"stacked"` (default, `[q; q̇]`) or `"interleaved"` (`[q1, q̇1, q2, q̇2, …]`).
    #[serde(default)]
    pub state_order: Option<String>,
}

/// `kind = "second_order"`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SecondOrderSpec {
    /// The section's `kind` (already dispatched on).
    #[allow(dead_code)]
    pub kind: String,
    /// Inertia matrix rows.
    #[serde(rename = "M0")]
    pub m0: Vec<Vec<f64>>,
    /// Damping matrix rows.
    #[serde(rename = "D0")]
    pub d0: Vec<Vec<f64>>,
    /// Stiffness matrix rows (zero when absent).
    #[serde(rename = "K0", default)]
    pub k0: Option<Vec<Vec<f64>>>,
    /// Measured joint indices (0-based); all joints when absent.
    #[serde(default)]
    pub measured: Option<Vec<usize>>,
}

/// The `[discretize]` section.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscretizeSpec {
    /// Sample time in seconds.
    pub ts: f64,
    /// Method name (default `"zoh"`).
    #[serde(default)]
    pub method: Option<String>,
    /// Tustin prewarp frequency in rad/s.
    #[serde(default)]
    pub prewarp: Option<f64>,
}

/// Parses `"-2+1j"`, `"3j"`, `"-0.5"`, `"1-2i"` into a complex number.
pub fn parse_complex(text: &str) -> Option<luenberger::Complex<f64>> {
    let s: String = text.chars().filter(|c| !c.is_whitespace()).collect();
    if s.is_empty() {
        return None;
    }
    let Some(body) = s.strip_suffix('j').or_else(|| s.strip_suffix('i')) else {
        return s.parse::<f64>().ok().filter(|x| x.is_finite()).map(|re| luenberger::Complex::new(re, 0.0));
    };
    // Split at the last sign that is not leading and not an exponent sign.
    let bytes = body.as_bytes();
    let split = (1..bytes.len())
        .rev()
        .find(|&i| (bytes[i] == b'+' || bytes[i] == b'-') && !matches!(bytes[i - 1], b'e' | b'E'));
    let (re, im) = match split {
        Some(i) => (&body[..i], &body[i..]),
        None => ("0", body),
    };
    let re: f64 = re.parse().ok()?;
    let im: f64 = match im {
        "" | "+" => 1.0,
        "-" => -1.0,
        x => x.parse().ok()?,
    };
    (re.is_finite() && im.is_finite()).then_some(luenberger::Complex::new(re, im))
}

/// Reads and parses a design file (TOML, or JSON when the extension is `.json`).
///
/// # Errors
/// A [`FileError`] naming the file, line and field for unreadable files, syntax errors, missing
/// or unknown fields and wrong value types.
pub fn load(path: &Path) -> Result<DesignFile, FileError> {
    let text = read_limited(path, MAX_FILE_BYTES)?;
    parse(path, &text)
}

/// Largest design file (and URDF, through the CLI) read: 16 MiB. A design file is a few hundred
/// bytes and the largest robot description in common use a few megabytes; the limit keeps
/// `luenberger design /dev/zero` from growing without bound.
pub const MAX_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// Reads at most `limit` bytes of UTF-8 text; a longer input is an error that says so.
///
/// # Errors
/// A [`FileError`] for an unreadable file, a file above the limit, or text that is not UTF-8.
pub fn read_limited(path: &Path, limit: u64) -> Result<String, FileError> {
    use std::io::Read as _;
    let fail = |message: String| FileError {
        path: path.to_path_buf(),
        line: None,
        column: None,
        field: None,
        message,
    };
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(|e| fail(format!("cannot read the file: {e}")))?;
    if bytes.len() as u64 > limit {
        return Err(fail(format!("the file is larger than the limit of {limit} bytes")));
    }
    String::from_utf8(bytes).map_err(|e| fail(format!("the file is not UTF-8 text: {e}")))
}

/// Parses design-file text; `path` is used for messages and to pick JSON (`.json`) or TOML.
///
/// # Errors
/// As [`load`].
pub fn parse(path: &Path, text: &str) -> Result<DesignFile, FileError> {
    let is_json = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let kind = match decode::<KindOnly>(path, text, is_json) {
        Ok(k) => k.model.kind,
        // Syntax errors, a missing [model] or kind: report them as the full parse would.
        Err(e) if e.field.as_deref() != Some("kind") || !e.message.contains("missing") => {
            return Err(decode::<Typed<toml::Value>>(path, text, is_json).err().unwrap_or(e))
        }
        Err(mut e) => {
            e.field = Some("model.kind".to_string());
            e.message = format!("missing field `kind` (one of {MODEL_KINDS})");
            return Err(e);
        }
    };
    fn build<S>(t: Typed<S>, wrap: fn(S) -> ModelSpec, path: &Path, text: &str) -> DesignFile {
        DesignFile {
            name: t.name,
            model: wrap(t.model),
            discretize: t.discretize,
            observer: t.observer,
            controller: t.controller,
            kalman: t.kalman,
            lqr: t.lqr,
            tune: t.tune,
            deploy: t.deploy,
            simulate: t.simulate,
            source: path.to_path_buf(),
            text: text.to_string(),
        }
    }
    match kind.as_str() {
        "matrices" => Ok(build(decode(path, text, is_json)?, ModelSpec::Matrices, path, text)),
        "joints" => Ok(build(decode(path, text, is_json)?, ModelSpec::Joints, path, text)),
        "second_order" => Ok(build(decode(path, text, is_json)?, ModelSpec::SecondOrder, path, text)),
        "urdf" => Ok(build(decode(path, text, is_json)?, ModelSpec::Urdf, path, text)),
        other => Err(FileError {
            path: path.to_path_buf(),
            line: locate(text, "model", "kind"),
            column: None,
            field: Some("model.kind".to_string()),
            message: format!("unknown model kind \"{other}\"; expected one of {MODEL_KINDS}"),
        }),
    }
}

/// Deserializes the whole text as `T`, turning the parser's error into a [`FileError`] with line,
/// column and (from the message, or from the key on the offending line) the field.
fn decode<T: serde::de::DeserializeOwned>(path: &Path, text: &str, is_json: bool) -> Result<T, FileError> {
    let (line, column, message) = if is_json {
        match serde_json::from_str(text) {
            Ok(v) => return Ok(v),
            Err(e) => (Some(e.line()).filter(|&l| l > 0), Some(e.column()).filter(|&c| c > 0), e.to_string()),
        }
    } else {
        match toml::from_str(text) {
            Ok(v) => return Ok(v),
            Err(e) => {
                let (l, c) = e.span().map_or((None, None), |s| {
                    let (l, c) = line_col(text, s.start);
                    (Some(l), Some(c))
                });
                (l, c, e.message().trim().to_string())
            }
        }
    };
    // Only "unknown/missing/duplicate field `x`" name a field in backticks; in "invalid type:
    // floating point `0.0`" or "expected `]`" the backticks hold a value or a token.
    let named = ["unknown field `", "missing field `", "duplicate field `", "duplicate key `"]
        .iter()
        .find_map(|p| message.find(p).map(|i| &message[i + p.len() - 1..]))
        .and_then(backticked);
    let field = match named {
        Some(key) => Some(match line.and_then(|l| section_at_line(text, l, is_json)) {
            Some(s) if !s.is_empty() && !key.contains('.') => format!("{s}.{key}"),
            _ => key,
        }),
        None => line.and_then(|l| key_on_line(text, l, is_json)),
    };
    Err(FileError { path: path.to_path_buf(), line, column, field, message })
}

/// The TOML section (`[name]` header) that line `line` (1-based) belongs to; `None` for JSON.
fn section_at_line(text: &str, line: usize, is_json: bool) -> Option<String> {
    if is_json {
        return None;
    }
    text.lines()
        .take(line)
        .filter_map(|l| {
            l.trim().strip_prefix('[').map(|r| r.split(']').next().unwrap_or("").trim().to_string())
        })
        .last()
}

/// `section.key` of the assignment on 1-based line `line` (TOML), or the quoted key (JSON).
fn key_on_line(text: &str, line: usize, is_json: bool) -> Option<String> {
    let raw = text.lines().nth(line.checked_sub(1)?)?;
    if is_json {
        return backticked(&raw.replace('"', "`"));
    }
    let key = raw.split('=').next()?.trim();
    if key.is_empty() || key.starts_with('[') || !raw.contains('=') {
        return None;
    }
    let key = key.trim_matches('"');
    Some(match section_at_line(text, line, false) {
        Some(s) => format!("{s}.{key}"),
        None => key.to_string(),
    })
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(before.len(), |i| before.len() - i - 1) + 1;
    (line, col)
}

/// The first name in backticks in a serde message ("unknown field `x`" → `x`).
fn backticked(msg: &str) -> Option<String> {
    let start = msg.find('`')? + 1;
    let len = msg[start..].find('`')?;
    Some(msg[start..start + len].to_string())
}

impl DesignFile {
    /// A [`FileError`] about `section.key`, with the line of that key when it can be found.
    pub fn error(&self, section: &str, key: &str, message: impl Into<String>) -> FileError {
        FileError {
            path: self.source.clone(),
            line: locate(&self.text, section, key),
            column: None,
            field: Some(if section.is_empty() { key.to_string() } else { format!("{section}.{key}") }),
            message: message.into(),
        }
    }

    /// The model the file describes, continuous or discrete.
    ///
    /// # Errors
    /// A [`FileError`] naming the field for matrices of the wrong shape, non-finite numbers,
    /// mismatched joint lists, a singular `M0`, a bad sample time, …
    pub fn model(&self) -> Result<StateSpace, FileError> {
        match &self.model {
            ModelSpec::Matrices(m) => self.matrices_model(m),
            ModelSpec::Joints(j) => self.joints_model(j).map(StateSpace::Continuous),
            ModelSpec::SecondOrder(s) => self.second_order_model(s).map(StateSpace::Continuous),
            ModelSpec::Urdf(u) => self.urdf_model(u).map(|l| StateSpace::Continuous(l.system)),
        }
    }

    /// The `[discretize]` settings as a sample time and a method, if the section is present.
    ///
    /// # Errors
    /// A [`FileError`] for an unknown method name or a prewarp given for a method other than Tustin.
    pub fn discretization(&self) -> Result<Option<(f64, Method)>, FileError> {
        let Some(spec) = &self.discretize else { return Ok(None) };
        let mut method: Method = match &spec.method {
            None => Method::Zoh,
            Some(name) => name
                .parse()
                .map_err(|e: luenberger::Error| self.error("discretize", "method", e.to_string()))?,
        };
        if let Some(w) = spec.prewarp {
            match &mut method {
                Method::Tustin { prewarp } => *prewarp = Some(w),
                other => {
                    return Err(self.error(
                        "discretize",
                        "prewarp",
                        format!(
                            "a prewarp frequency only applies to method \"tustin\", not \"{}\"",
                            other.name()
                        ),
                    ))
                }
            }
        }
        Ok(Some((spec.ts, method)))
    }

    /// The discrete model: the file's own discrete model, or the continuous one discretized with
    /// the `[discretize]` settings (or with `override_ts_method` when given). `None` for a continuous
    /// model without discretization settings.
    ///
    /// # Errors
    /// A [`FileError`] for an invalid model, sample time, method or prewarp frequency.
    pub fn discrete_model(
        &self,
        override_ts_method: Option<(f64, Method)>,
    ) -> Result<Option<DiscreteStateSpace>, FileError> {
        match self.model()? {
            StateSpace::Discrete(d) => Ok(Some(d)),
            StateSpace::Continuous(c) => {
                let settings = match override_ts_method {
                    Some(s) => Some(s),
                    None => self.discretization()?,
                };
                let Some((ts, method)) = settings else { return Ok(None) };
                discretize(&c, ts, method).map(Some).map_err(|e| {
                    let key = match e {
                        // An exponential that overflows comes from ‖A‖·ts: the sample time is what to change.
                        luenberger::Error::SampleTime(_) | luenberger::Error::Overflow { .. } => "ts",
                        luenberger::Error::InvalidArgument { .. } => "prewarp",
                        _ => "method",
                    };
                    self.error("discretize", key, e.to_string())
                })
            }
        }
    }

    fn matrix(&self, key: &str, rows: &[Vec<f64>]) -> Result<DMatrix<f64>, FileError> {
        luenberger::serde_rows::from_rows(rows).map_err(|e| self.error("model", key, e))
    }

    fn model_error(&self, e: luenberger::Error) -> FileError {
        let key = match &e {
            luenberger::Error::Shape { what, .. }
            | luenberger::Error::Empty { what }
            | luenberger::Error::NonFinite { what, .. }
            | luenberger::Error::InvalidArgument { what, .. }
            | luenberger::Error::NotPositiveDefinite { what, .. }
            | luenberger::Error::Singular { what, .. } => what.to_string(),
            luenberger::Error::SampleTime(_) => "ts".to_string(),
            _ => "kind".to_string(),
        };
        self.error("model", &key, e.to_string())
    }

    fn matrices_model(&self, m: &MatricesSpec) -> Result<StateSpace, FileError> {
        let a = self.matrix("A", &m.a)?;
        let b = self.matrix("B", &m.b)?;
        let c = self.matrix("C", &m.c)?;
        let d = m.d.as_ref().map(|d| self.matrix("D", d)).transpose()?;
        match m.domain.as_deref().unwrap_or("continuous") {
            "continuous" => {
                if m.ts.is_some() {
                    return Err(self.error(
                        "model",
                        "ts",
                        "a continuous model has no sample time (set domain = \"discrete\")",
                    ));
                }
                ContinuousStateSpace::new(a, b, c, d)
                    .map(StateSpace::Continuous)
                    .map_err(|e| self.model_error(e))
            }
            "discrete" => {
                let ts = m.ts.ok_or_else(|| {
                    self.error("model", "ts", "a discrete model needs its sample time `ts`")
                })?;
                if let Some(spec) = &self.discretize {
                    // Settings that would be dropped are a conflict, not a default.
                    return Err(self.error(
                        "discretize",
                        "ts",
                        format!(
                            "the model is already discrete (model.ts = {ts}); a [discretize] section (ts = {}) conflicts with it: remove one of them",
                            spec.ts
                        ),
                    ));
                }
                DiscreteStateSpace::new(a, b, c, d, ts)
                    .map(StateSpace::Discrete)
                    .map_err(|e| self.model_error(e))
            }
            other => Err(self.error(
                "model",
                "domain",
                format!("unknown domain \"{other}\"; expected \"continuous\" or \"discrete\""),
            )),
        }
    }

    fn joints_model(&self, j: &JointsSpec) -> Result<ContinuousStateSpace, FileError> {
        let order: StateOrder = match j.state_order.as_deref() {
            None => StateOrder::Stacked,
            Some(name) => name
                .parse()
                .map_err(|e: luenberger::Error| self.error("model", "state_order", e.to_string()))?,
        };
        luenberger::joint_model(&j.d, &j.b, order).map_err(|e| self.model_error(e))
    }

    /// The linearization a `kind = "urdf"` model describes.
    ///
    /// # Errors
    /// A [`FileError`] naming the field (`path`, `joints`, `lock`, `q0`, …) for every robot error.
    pub fn urdf_model(&self, u: &UrdfSpec) -> Result<luenberger_robot::Linearization, FileError> {
        use luenberger_robot::{
            linearize, load_urdf_file, LinearizeOptions, MimicMode, ModelOptions, RobotError, Workspace,
        };
        let base = self.source.parent().map(Path::to_path_buf).unwrap_or_default();
        let path = base.join(&u.path);
        let gravity = match u.gravity.as_deref() {
            None => [0.0, 0.0, -9.81],
            Some([x, y, z]) => [*x, *y, *z],
            Some(g) => {
                return Err(self.error("model", "gravity", format!("needs 3 components, got {}", g.len())))
            }
        };
        let mimic = match u.mimic.as_deref() {
            None | Some("follow") => MimicMode::Follow,
            Some("lock") => MimicMode::Lock,
            Some(other) => {
                return Err(self.error(
                    "model",
                    "mimic",
                    format!("unknown mimic mode \"{other}\"; expected \"follow\" or \"lock\""),
                ))
            }
        };
        let options = ModelOptions {
            joints: u.joints.clone(),
            lock: u.lock.iter().flatten().map(|(k, v)| (k.clone(), *v)).collect(),
            mimic,
            gravity,
        };
        let field = |e: &RobotError| -> &'static str {
            match e {
                RobotError::UnknownJoint { context, .. } | RobotError::JointSelection { context, .. } => {
                    if context.contains("lock") {
                        "lock"
                    } else if context.contains("measured") {
                        "measured"
                    } else if context.contains("selection") {
                        "joints"
                    } else {
                        "path"
                    }
                }
                RobotError::InvalidValue { what, .. } if what.starts_with("lock") => "lock",
                RobotError::InvalidValue { what, .. } if what.starts_with("gravity") => "gravity",
                RobotError::InvalidValue { what, .. } if what.starts_with("qd0") => "qd0",
                RobotError::InvalidValue { what, .. } if what.starts_with("tau0") => "tau0",
                RobotError::InvalidValue { what, .. } if what.starts_with("q0") => "q0",
                RobotError::InvalidValue { what, .. } if what.contains("measured") => "measured",
                RobotError::Length { what, .. } => what,
                RobotError::NoJoints => "joints",
                _ => "path",
            }
        };
        let wrap = |e: RobotError| {
            let msg = match &e {
                RobotError::Io { .. } | RobotError::Xml(_) | RobotError::Urdf(_) => format!("{e}"),
                _ => format!("{} ({})", e, path.display()),
            };
            self.error("model", field(&e), msg)
        };
        let model = load_urdf_file(&path, &options).map_err(wrap)?;
        let mut ws = Workspace::new(&model);
        let q0 = u.q0.to_vector(&model, "q0").map_err(|e| self.error("model", "q0", e.to_string()))?;
        let qd0 = u
            .qd0
            .as_ref()
            .map(|v| v.to_vector(&model, "qd0"))
            .transpose()
            .map_err(|e| self.error("model", "qd0", e.to_string()))?;
        let tau0 = u
            .tau0
            .as_ref()
            .map(|v| v.to_vector(&model, "tau0"))
            .transpose()
            .map_err(|e| self.error("model", "tau0", e.to_string()))?;
        let opts =
            LinearizeOptions { qd0, tau0, measured: u.measured.clone(), ..LinearizeOptions::default() };
        linearize(&model, &mut ws, &q0, &opts).map_err(wrap)
    }

    fn second_order_model(&self, s: &SecondOrderSpec) -> Result<ContinuousStateSpace, FileError> {
        let m0 = self.matrix("M0", &s.m0)?;
        let d0 = self.matrix("D0", &s.d0)?;
        let k0 = s.k0.as_ref().map(|k| self.matrix("K0", k)).transpose()?;
        luenberger::second_order_model(&m0, &d0, k0.as_ref(), s.measured.as_deref())
            .map_err(|e| self.model_error(e))
    }
}

/// 1-based line of `key = …` inside `[section]` (TOML) or of `"key"` (JSON), if present.
fn locate(text: &str, section: &str, key: &str) -> Option<usize> {
    let mut current = String::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if let Some(rest) = line.strip_prefix('[') {
            // `[observer]  # comment`: the header ends at the first `]`.
            current = rest.split(']').next().unwrap_or("").trim().to_string();
            continue;
        }
        if current == section || (section.is_empty() && current.is_empty()) {
            if let Some(rest) = line.strip_prefix(key) {
                if rest.trim_start().starts_with('=') {
                    return Some(i + 1);
                }
            }
        }
    }
    // JSON (or a quoted TOML key): the key inside its section's object, not its first occurrence
    // anywhere in the file.
    let quoted = format!("\"{key}\"");
    let start = if section.is_empty() {
        0
    } else {
        let header = format!("\"{section}\"");
        text.lines().position(|l| l.contains(&header)).unwrap_or(0)
    };
    text.lines().enumerate().skip(start).find(|(_, l)| l.contains(&quoted)).map(|(i, _)| i + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Numbers that serde_json's default (approximate) float parser reads one ulp off; found by a
    /// sweep of shortest-representation decimals, as Python's `json.dumps` writes them.
    const HARD: [&str; 6] = [
        "3.9040826882311124",
        "3.8884273924873196",
        "3.8847604676587597",
        "5.3341468365222156",
        "3.9383480866340004",
        "5.4375025926749718e-33",
    ];

    fn matrices(file: &DesignFile) -> &MatricesSpec {
        match &file.model {
            ModelSpec::Matrices(m) => m,
            _ => panic!("not a matrices model"),
        }
    }

    #[test]
    fn json_and_toml_design_files_keep_every_number_exactly() {
        let row = HARD.join(", ");
        let json = format!(
            r#"{{"model": {{"kind": "matrices", "domain": "discrete", "ts": 0.1,
                "A": [[{row}]], "B": [[{row}]], "C": [[{row}]]}}}}"#
        );
        let toml = format!(
            "[model]\nkind = \"matrices\"\ndomain = \"discrete\"\nts = 0.1\nA = [[{row}]]\nB = [[{row}]]\nC = [[{row}]]\n"
        );
        let want: Vec<u64> = HARD.iter().map(|t| t.parse::<f64>().unwrap().to_bits()).collect();
        for (name, text) in [("d.json", json), ("d.toml", toml)] {
            let file = parse(Path::new(name), &text).unwrap();
            let m = matrices(&file);
            for rows in [&m.a, &m.b, &m.c] {
                let got: Vec<u64> = rows[0].iter().map(|v| v.to_bits()).collect();
                assert_eq!(got, want, "{name}: a number was not read exactly");
            }
        }
    }
}
