//! Semantic tokens from the lexer: keywords and directives, built-in functions, program
//! names, parameters, variables, numbers, strings, comments, operators. The index only says
//! which names are a program's parameters.

use lsp_types::{SemanticToken, SemanticTokenModifier, SemanticTokenType, SemanticTokensLegend};

use super::text::Encoding;
use super::workspace::Analysis;
use crate::lexer::{Kw, Token, Word, lex};
use crate::parser::Builtin;

/// The token types, in legend order.
pub const TYPES: &[SemanticTokenType] = &[
    SemanticTokenType::KEYWORD,
    SemanticTokenType::FUNCTION,
    SemanticTokenType::VARIABLE,
    SemanticTokenType::PARAMETER,
    SemanticTokenType::STRING,
    SemanticTokenType::NUMBER,
    SemanticTokenType::COMMENT,
    SemanticTokenType::OPERATOR,
];

const KEYWORD: u32 = 0;
const FUNCTION: u32 = 1;
const VARIABLE: u32 = 2;
const PARAMETER: u32 = 3;
const STRING: u32 = 4;
const NUMBER: u32 = 5;
const COMMENT: u32 = 6;
const OPERATOR: u32 = 7;

/// The modifiers, in legend order.
pub const MODIFIERS: &[SemanticTokenModifier] = &[
    SemanticTokenModifier::DECLARATION,
    SemanticTokenModifier::DEFAULT_LIBRARY,
];

const DECLARATION: u32 = 1;
const DEFAULT_LIBRARY: u32 = 2;

/// The legend announced at `initialize`.
pub fn legend() -> SemanticTokensLegend {
    SemanticTokensLegend {
        token_types: TYPES.to_vec(),
        token_modifiers: MODIFIERS.to_vec(),
    }
}

/// The semantic tokens of a whole module, delta-encoded.
pub fn semantic_tokens(analysis: &Analysis, encoding: Encoding) -> Vec<SemanticToken> {
    let text = &analysis.text;
    let tokens = lex(text);
    let programs = &analysis.index.programs;
    let mut program = 0;
    let mut out = Vec::with_capacity(tokens.len());
    let (mut last_line, mut last_start) = (0u32, 0u32);
    let mut line_first = true;
    for (index, &(token, span)) in tokens.iter().enumerate() {
        if token == Token::Newline {
            line_first = true;
            continue;
        }
        let first_on_line = std::mem::replace(&mut line_first, false);
        while program < programs.len() && programs[program].span.end < span.start {
            program += 1;
        }
        let current = programs
            .get(program)
            .filter(|info| info.span.start <= span.start);
        let previous = index
            .checked_sub(1)
            .map(|before| tokens[before].0)
            .filter(|token| *token != Token::Newline);
        let called = matches!(tokens.get(index + 1), Some((Token::LParen, _)));
        let kind = match token {
            Token::Word(Word::Kw(_)) | Token::Directive(_) => Some((KEYWORD, 0)),
            Token::Word(Word::Name(name)) | Token::StringName(name) | Token::PointName(name) => {
                if called && Builtin::lookup(name).is_some() {
                    Some((FUNCTION, DEFAULT_LIBRARY))
                } else if matches!(previous, Some(Token::Directive(d)) if d.eq_ignore_ascii_case(".PROGRAM"))
                {
                    Some((FUNCTION, DECLARATION))
                } else if matches!(previous, Some(Token::Word(Word::Kw(Kw::Call | Kw::ReactE))))
                    || is_react_program(&tokens, index)
                {
                    Some((FUNCTION, 0))
                } else if current.is_some_and(|info| {
                    info.params
                        .iter()
                        .any(|param| param.name.text.eq_ignore_ascii_case(name))
                }) {
                    Some((PARAMETER, 0))
                } else {
                    Some((VARIABLE, 0))
                }
            }
            Token::Number(_) if first_on_line => Some((NUMBER, DECLARATION)),
            Token::Number(_) => Some((NUMBER, 0)),
            Token::Str(_) | Token::UnterminatedStr(_) => Some((STRING, 0)),
            Token::Comment(_) => Some((COMMENT, 0)),
            Token::Assign
            | Token::Eq
            | Token::Ne
            | Token::Lt
            | Token::Gt
            | Token::Le
            | Token::Ge
            | Token::Plus
            | Token::Minus
            | Token::Star
            | Token::Slash
            | Token::Caret
            | Token::Colon => Some((OPERATOR, 0)),
            _ => None,
        };
        let Some((token_type, modifiers)) = kind else {
            continue;
        };
        let start = analysis.lines.position(text, span.start, encoding);
        let end = analysis.lines.position(text, span.end, encoding);
        // Tokens never span lines (a comment or string ends at its line break).
        let length = if end.line == start.line {
            end.character - start.character
        } else {
            continue;
        };
        let delta_line = start.line - last_line;
        let delta_start = if delta_line == 0 {
            start.character - last_start
        } else {
            start.character
        };
        out.push(SemanticToken {
            delta_line,
            delta_start,
            length,
            token_type,
            token_modifiers_bitset: modifiers,
        });
        last_line = start.line;
        last_start = start.character;
    }
    out
}

/// `REACT sig, prog` / `REACTI sig, prog`: the name after the statement's first comma.
fn is_react_program(tokens: &[(Token<'_>, crate::ast::Span)], index: usize) -> bool {
    if !matches!(tokens.get(index.wrapping_sub(1)), Some((Token::Comma, _))) {
        return false;
    }
    let line_start = tokens[..index]
        .iter()
        .rposition(|(token, _)| *token == Token::Newline)
        .map_or(0, |newline| newline + 1);
    let line = &tokens[line_start..index];
    let first = match line.first() {
        Some((Token::Number(_), _)) => line.get(1),
        other => other,
    };
    matches!(
        first,
        Some((Token::Word(Word::Kw(Kw::React | Kw::ReactI)), _))
    ) && line
        .iter()
        .filter(|(token, _)| *token == Token::Comma)
        .count()
        == 1
}
