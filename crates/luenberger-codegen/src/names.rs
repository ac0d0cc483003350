//! Identifiers: a design name made a valid identifier in every target, checked against each
//! target's reserved words.

use crate::error::CodegenError;
use serde::Serialize;

/// Longest base name accepted (MATLAB identifiers stop at 63 characters; the longest suffix added
/// is `_controller`).
pub const MAX_NAME_LEN: usize = 40;

/// The identifiers derived from one base name.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Names {
    /// `snake_case` (C prefixes, Python, Octave, Rust module and file names, C++ namespace).
    pub snake: String,
    /// `UpperCamelCase` (Java classes, Wolfram symbols).
    pub camel: String,
    /// `SCREAMING_SNAKE_CASE` (C macros).
    pub upper: String,
}

const C_CPP: &[&str] = &[
    "alignas",
    "alignof",
    "and",
    "and_eq",
    "asm",
    "auto",
    "bitand",
    "bitor",
    "bool",
    "break",
    "case",
    "catch",
    "char",
    "char8_t",
    "char16_t",
    "char32_t",
    "class",
    "compl",
    "concept",
    "const",
    "consteval",
    "constexpr",
    "constinit",
    "const_cast",
    "continue",
    "co_await",
    "co_return",
    "co_yield",
    "decltype",
    "default",
    "delete",
    "do",
    "double",
    "dynamic_cast",
    "else",
    "enum",
    "explicit",
    "export",
    "extern",
    "false",
    "float",
    "for",
    "friend",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "mutable",
    "namespace",
    "new",
    "noexcept",
    "not",
    "not_eq",
    "nullptr",
    "operator",
    "or",
    "or_eq",
    "private",
    "protected",
    "public",
    "register",
    "reinterpret_cast",
    "requires",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "static_assert",
    "static_cast",
    "struct",
    "switch",
    "template",
    "this",
    "thread_local",
    "throw",
    "true",
    "try",
    "typedef",
    "typeid",
    "typename",
    "union",
    "unsigned",
    "using",
    "virtual",
    "void",
    "volatile",
    "wchar_t",
    "while",
    "xor",
    "xor_eq",
    "eigen",
    "std",
    "main",
];
const PYTHON: &[&str] = &[
    "false", "none", "true", "and", "as", "assert", "async", "await", "break", "class", "continue", "def",
    "del", "elif", "else", "except", "finally", "for", "from", "global", "if", "import", "in", "is",
    "lambda", "nonlocal", "not", "or", "pass", "raise", "return", "try", "while", "with", "yield", "numpy",
    "np",
];
const MATLAB: &[&str] = &[
    "break",
    "case",
    "catch",
    "classdef",
    "continue",
    "else",
    "elseif",
    "end",
    "for",
    "function",
    "global",
    "if",
    "otherwise",
    "parfor",
    "persistent",
    "return",
    "spmd",
    "switch",
    "try",
    "while",
    "methods",
    "properties",
    "events",
    "enumeration",
    "unwind_protect",
    "end_try_catch",
    "endfunction",
    "endif",
    "endwhile",
    "endfor",
];
const RUST: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "false",
    "fn", "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return",
    "self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where", "while",
    "abstract", "become", "box", "do", "final", "gen", "macro", "override", "priv", "try", "typeof",
    "unsized", "virtual", "yield", "core", "std",
];
const JAVA: &[&str] = &[
    "abstract",
    "assert",
    "boolean",
    "break",
    "byte",
    "case",
    "catch",
    "char",
    "class",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extends",
    "final",
    "finally",
    "float",
    "for",
    "goto",
    "if",
    "implements",
    "import",
    "instanceof",
    "int",
    "interface",
    "long",
    "native",
    "new",
    "package",
    "private",
    "protected",
    "public",
    "return",
    "short",
    "static",
    "strictfp",
    "super",
    "switch",
    "synchronized",
    "this",
    "throw",
    "throws",
    "transient",
    "try",
    "void",
    "volatile",
    "while",
    "var",
    "record",
    "yield",
    "sealed",
    "permits",
    "true",
    "false",
    "null",
];
// Wolfram symbols are CamelCase with the System` context's names capitalised; a base name whose
// CamelCase form is a built-in would shadow it.
const WOLFRAM: &[&str] =
    &["List", "Dot", "Module", "Table", "If", "Print", "Block", "With", "Function", "Set"];

impl Names {
    /// Derives the identifiers from `name`: ASCII letters, digits, `_`, `-`, `.` and spaces are
    /// accepted (the last three become `_`), it must start with a letter, and its forms must not
    /// be a reserved word of any target.
    ///
    /// # Errors
    /// [`CodegenError::InvalidName`] saying why.
    ///
    /// # Examples
    /// ```
    /// let n = luenberger_codegen::Names::new("two-dof arm").unwrap();
    /// assert_eq!((n.snake.as_str(), n.camel.as_str(), n.upper.as_str()), ("two_dof_arm", "TwoDofArm", "TWO_DOF_ARM"));
    /// assert!(luenberger_codegen::Names::new("class").is_err());
    /// assert!(luenberger_codegen::Names::new("2dof").is_err());
    /// ```
    pub fn new(name: &str) -> Result<Names, CodegenError> {
        let bad = |reason: String| CodegenError::InvalidName { name: name.to_string(), reason };
        if name.is_empty() {
            return Err(bad("is empty".into()));
        }
        if name.len() > MAX_NAME_LEN {
            return Err(bad(format!("is longer than {MAX_NAME_LEN} characters")));
        }
        if let Some(ch) =
            name.chars().find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | ' ')))
        {
            return Err(bad(format!("contains {ch:?}; use ASCII letters, digits, '_', '-', '.' or spaces")));
        }
        if !name.starts_with(|c: char| c.is_ascii_alphabetic()) {
            return Err(bad("must start with a letter".into()));
        }
        let mut snake = String::new();
        for c in name.chars() {
            let c = if matches!(c, '-' | '.' | ' ') { '_' } else { c.to_ascii_lowercase() };
            if !(c == '_' && snake.ends_with('_')) {
                snake.push(c);
            }
        }
        let snake = snake.trim_end_matches('_').to_string();
        let camel: String = snake
            .split('_')
            .filter(|p| !p.is_empty())
            .map(|p| {
                let mut cs = p.chars();
                match cs.next() {
                    Some(f) => f.to_ascii_uppercase().to_string() + cs.as_str(),
                    None => String::new(),
                }
            })
            .collect();
        let upper = snake.to_ascii_uppercase();
        for (lang, words) in
            [("C/C++", C_CPP), ("Python", PYTHON), ("MATLAB/Octave", MATLAB), ("Rust", RUST), ("Java", JAVA)]
        {
            if words.contains(&snake.as_str()) {
                return Err(bad(format!("\"{snake}\" is a reserved word in {lang}")));
            }
        }
        if WOLFRAM.contains(&camel.as_str()) || JAVA.contains(&camel.as_str()) {
            return Err(bad(format!("\"{camel}\" is a reserved symbol in the Wolfram Language or Java")));
        }
        Ok(Names { snake, camel, upper })
    }
}
