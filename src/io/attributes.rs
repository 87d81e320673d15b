//! The attribute string of a TCP `FOPEN` (V+ Language Reference Guide, FOPEN, "Using FOPEN
//! with TCP", Table 2-8): an optional server name, then `/KEYWORD argument` attributes in any
//! order, keywords in any case and abbreviated while unambiguous, the last of a repeated
//! attribute winning. Spaces between an attribute and its argument are optional
//! (`"/LOCAL_PORT" + $ENCODE(p)` composes `/LOCAL_PORT260`).

use super::codes;

/// The TCP attributes RPL knows: the four of the reference guide and `/ADDRESS` (the
/// server's numeric address, an alternative to naming it first).
const KEYWORDS: &[&str] = &[
    "BUFFER_SIZE",
    "CLIENTS",
    "LOCAL_PORT",
    "REMOTE_PORT",
    "ADDRESS",
];

/// The default `/BUFFER_SIZE` (the guide's: 1024 bytes).
pub const DEFAULT_BUFFER_SIZE: usize = 1024;
/// The largest `/BUFFER_SIZE` RPL accepts.
pub const MAX_BUFFER_SIZE: usize = 65_536;
/// The most clients one server takes (`/CLIENTS`).
pub const MAX_CLIENTS: usize = 64;

/// A parsed attribute string.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TcpAttributes {
    /// The text before the first attribute (a client's server name), trimmed.
    pub name: String,
    /// `/ADDRESS a.b.c.d`.
    pub address: Option<String>,
    /// `/LOCAL_PORT p` (`None`: a port the host assigns).
    pub local_port: Option<u16>,
    /// `/REMOTE_PORT p`.
    pub remote_port: Option<u16>,
    /// `/CLIENTS n` (1 when omitted).
    pub clients: usize,
    /// `/BUFFER_SIZE b`.
    pub buffer_size: usize,
}

/// Parses `text`; an error is the V+ status code FOPEN reports (`-476` *Invalid qualifier*
/// for an unknown or ambiguous keyword, `-402` *Illegal value* for a bad argument).
pub fn parse(text: &str) -> Result<TcpAttributes, i32> {
    let mut attributes = TcpAttributes {
        name: String::new(),
        address: None,
        local_port: None,
        remote_port: None,
        clients: 1,
        buffer_size: DEFAULT_BUFFER_SIZE,
    };
    let mut pieces = text.split('/');
    attributes.name = pieces.next().unwrap_or("").trim().to_string();
    for piece in pieces {
        let keyword_end = piece
            .find(|c: char| !(c.is_ascii_alphabetic() || c == '_'))
            .unwrap_or(piece.len());
        let (keyword, argument) = piece.split_at(keyword_end);
        let argument = argument.trim();
        let keyword = resolve(keyword)?;
        let number =
            || -> Result<u64, i32> { argument.parse::<u64>().map_err(|_| codes::ILLEGAL_VALUE) };
        let port =
            || -> Result<u16, i32> { u16::try_from(number()?).map_err(|_| codes::ILLEGAL_VALUE) };
        match keyword {
            "BUFFER_SIZE" => {
                let size = number()?;
                if !(1..=MAX_BUFFER_SIZE as u64).contains(&size) {
                    return Err(codes::ILLEGAL_VALUE);
                }
                attributes.buffer_size = size as usize;
            }
            "CLIENTS" => {
                let clients = number()?;
                if !(1..=MAX_CLIENTS as u64).contains(&clients) {
                    return Err(codes::ILLEGAL_VALUE);
                }
                attributes.clients = clients as usize;
            }
            "LOCAL_PORT" => attributes.local_port = Some(port()?),
            "REMOTE_PORT" => {
                let port = port()?;
                if port == 0 {
                    return Err(codes::ILLEGAL_VALUE);
                }
                attributes.remote_port = Some(port);
            }
            _ => {
                if argument.is_empty() || argument.contains(char::is_whitespace) {
                    return Err(codes::ILLEGAL_VALUE);
                }
                attributes.address = Some(argument.to_string());
            }
        }
    }
    Ok(attributes)
}

/// The keyword `word` abbreviates (any case), or `-476`.
fn resolve(word: &str) -> Result<&'static str, i32> {
    if word.is_empty() {
        return Err(codes::INVALID_QUALIFIER);
    }
    let upper = word.to_ascii_uppercase();
    if let Some(exact) = KEYWORDS.iter().find(|k| **k == upper) {
        return Ok(exact);
    }
    let mut matches = KEYWORDS.iter().filter(|k| k.starts_with(&upper));
    match (matches.next(), matches.next()) {
        (Some(keyword), None) => Ok(keyword),
        _ => Err(codes::INVALID_QUALIFIER),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_guides_server_and_client_strings() {
        // RG FOPEN, Examples.
        let server = parse("/LOCAL_PORT 260 /CLIENTS 5 /BUFFER_SIZE 1024").unwrap();
        assert_eq!(server.local_port, Some(260));
        assert_eq!(server.clients, 5);
        assert_eq!(server.buffer_size, 1024);
        assert_eq!(server.name, "");
        let client = parse("server1 /REMOTE_PORT 260 /BUFFER_SIZE 1024").unwrap();
        assert_eq!(client.name, "server1");
        assert_eq!(client.remote_port, Some(260));
        assert_eq!(client.clients, 1);
    }

    #[test]
    fn defaults_case_abbreviations_and_glued_arguments() {
        let a = parse("").unwrap();
        assert_eq!((a.local_port, a.clients, a.buffer_size), (None, 1, 1024));
        // "/LOCAL_PORT" + $ENCODE(11002) + " /CLIENTS 1": no space before the number.
        let b = parse("/LOCAL_PORT11002 /clients 1 /buf 64").unwrap();
        assert_eq!(
            (b.local_port, b.clients, b.buffer_size),
            (Some(11002), 1, 64)
        );
        // The last of a repeated attribute wins.
        assert_eq!(parse("/CLIENTS 2 /CLIENTS 3").unwrap().clients, 3);
        let c = parse("/ADDRESS 127.0.0.1 /REMOTE_PORT 5000").unwrap();
        assert_eq!(c.address.as_deref(), Some("127.0.0.1"));
    }

    #[test]
    fn bad_attributes_are_v_plus_status_codes() {
        assert_eq!(parse("/COLOUR 3"), Err(codes::INVALID_QUALIFIER));
        // `/C` could be /CLIENTS only; `/` alone has no keyword.
        assert_eq!(parse("/C 4").unwrap().clients, 4);
        assert_eq!(parse("/ 4"), Err(codes::INVALID_QUALIFIER));
        assert_eq!(parse("/LOCAL_PORT 70000"), Err(codes::ILLEGAL_VALUE));
        assert_eq!(parse("/LOCAL_PORT -1"), Err(codes::ILLEGAL_VALUE));
        assert_eq!(parse("/CLIENTS 0"), Err(codes::ILLEGAL_VALUE));
        assert_eq!(parse("/BUFFER_SIZE 0"), Err(codes::ILLEGAL_VALUE));
        assert_eq!(parse("/REMOTE_PORT 0"), Err(codes::ILLEGAL_VALUE));
        assert_eq!(parse("/ADDRESS"), Err(codes::ILLEGAL_VALUE));
    }
}
