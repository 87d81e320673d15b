//! The table of syntax diagnostic codes. Codes are stable: tools and tests match on them.

macro_rules! codes {
    ($($variant:ident => $name:literal, $doc:literal;)*) => {
        /// A stable syntax diagnostic code, rendered as `rpl::syntax::<name>`.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Code {
            $(
                #[doc = $doc]
                $variant,
            )*
        }

        impl Code {
            /// Every code, in table order.
            pub const ALL: &'static [Code] = &[$(Code::$variant,)*];

            /// The full code, `rpl::syntax::<name>`.
            pub const fn as_str(self) -> &'static str {
                match self {
                    $(Code::$variant => concat!("rpl::syntax::", $name),)*
                }
            }

            /// What the code means (one line).
            pub const fn doc(self) -> &'static str {
                match self {
                    $(Code::$variant => $doc,)*
                }
            }
        }
    };
}

codes! {
    InvalidCharacter => "invalid_character",
        "A character that starts no token, such as `@` or `?` outside a string.";
    UnterminatedString => "unterminated_string",
        "A string literal without its closing `\"` before the end of the line.";
    NumberOutOfRange => "number_out_of_range",
        "A number literal too large for a real (beyond about 1.8e308, such as `1e309`): it would \
         read as infinity, which is never a value.";
    StringTooLong => "string_too_long",
        "A string literal longer than 128 characters, the most a V+ string holds.";
    ExpectedExpression => "expected_expression",
        "An operand is missing: `x = `, `MOVE`, `a + `.";
    ExpectedToken => "expected_token",
        "A token other than the one required here, such as a missing `)` or `THEN`.";
    TrailingTokens => "trailing_tokens",
        "Text after a complete statement on the same line (one statement per line).";
    UnknownStatement => "unknown_statement",
        "A line that starts with a word that is neither a statement nor an assigned variable; \
         often a misspelled keyword.";
    ExpectedStatement => "expected_statement",
        "A line that starts with something that cannot begin a statement.";
    AssignInCondition => "assign_in_condition",
        "`=` (assignment) used where a condition is expected; comparison is `==`.";
    BadFormat => "bad_format",
        "A TYPE / $ENCODE format specifier that does not exist or has numbers it does not take \
         (`/Q3`, `/I5.2`, `/N2`), or a `/` with no letter after it.";
    MisplacedFormat => "misplaced_format",
        "A format specifier (`/F8.2`) where a value is needed: outside TYPE items and $ENCODE \
         arguments.";
    KeywordAsName => "keyword_as_name",
        "A keyword where a name is needed, such as `SET grasp = ...` or `move = 3`: keywords \
         cannot name variables.";
    UnknownFunction => "unknown_function",
        "A name followed by `(` that is not a built-in function.";
    UnsupportedFunction => "unsupported_function",
        "A V+ function RPL does not provide (`STATE`, `TASK`, `$ERROR`, ...).";
    UnsupportedStatement => "unsupported_statement",
        "Warning: a V+ statement RPL recognises but does not execute (`ATTACH`, `DETACH`, ...).";
    IgnoredOperand => "ignored_operand",
        "Warning: an operand RPL reads and ignores (EXECUTE's task priorities).";
    InvalidLabel => "invalid_label",
        "A step label or label operand that is not an integer from 0 to 65535.";
    OperandCount => "operand_count",
        "A statement with too few or too many operands, such as `MOVEC p` or `DRIVE 1, 20`.";
    InvalidOperand => "invalid_operand",
        "An operand of the wrong form, such as a number where a program name is required.";
    InvalidModifier => "invalid_modifier",
        "A modifier word (`ALWAYS`, `MMPS`) on a statement that does not take it.";
    UntilNotAllowed => "until_not_allowed",
        "`UNTIL cond` after a statement that is not a motion.";
    InvalidTarget => "invalid_target",
        "Something that cannot be assigned on the left of `=`, or as a FOR, HERE or PROMPT variable.";
    UnclosedBlock => "unclosed_block",
        "An IF, WHILE, FOR, CASE or DO block that is not closed before the program ends.";
    UnmatchedEnd => "unmatched_end",
        "`END` without an open IF, WHILE, FOR or CASE block.";
    MismatchedEnd => "mismatched_end",
        "A block closed with the wrong word: `END` for a `DO` (which ends with `UNTIL`).";
    UnmatchedUntil => "unmatched_until",
        "`UNTIL` without an open `DO` block.";
    MisplacedElse => "misplaced_else",
        "`ELSE` outside an IF block, or a second ELSE in the same IF.";
    MisplacedCaseArm => "misplaced_case_arm",
        "`VALUE` or `ANY` outside a CASE block, a VALUE after ANY, or a second ANY.";
    StatementBeforeValue => "statement_before_value",
        "A statement between `CASE ... OF` and its first `VALUE`.";
    DeclarationAfterStatement => "declaration_after_statement",
        "`AUTO`, `LOCAL` or `GLOBAL` after an executable statement of the program.";
    NestingTooDeep => "nesting_too_deep",
        "Blocks or expressions nested deeper than the documented limits: 64 blocks, 32 expression \
         levels, 256 operators and brackets on one line.";
    MissingProgramEnd => "missing_program_end",
        "A `.PROGRAM` or data section without its `.END`.";
    UnmatchedDirectiveEnd => "unmatched_directive_end",
        "`.END` outside a program or data section.";
    UnknownDirective => "unknown_directive",
        "A line starting with `.` that is not `.PROGRAM`, `.END` or a data section header.";
    InvalidProgramHeader => "invalid_program_header",
        "A `.PROGRAM` line without a valid name and parameter list.";
    DuplicateProgram => "duplicate_program",
        "A second `.PROGRAM` of a name the module already defines (names ignore case): V+'s LOAD \
         refuses it (*Program already exists*).";
    StatementOutsideProgram => "statement_outside_program",
        "Program text outside `.PROGRAM ... .END`.";
    InvalidDataEntry => "invalid_data_entry",
        "A data-section entry with a bad name or value, or the wrong count of numbers.";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_unique_snake_case_and_documented() {
        let mut seen = std::collections::HashSet::new();
        for &code in Code::ALL {
            let name = code.as_str().strip_prefix("rpl::syntax::").unwrap_or("");
            assert!(!name.is_empty() && name.chars().all(|c| c.is_ascii_lowercase() || c == '_'));
            assert!(seen.insert(name), "duplicate code {name}");
            assert!(!code.doc().is_empty());
        }
    }
}
