//! Which requests the viewer answers, decided before any of them is served:
//!
//! - the `Host` (and the authority of an absolute request target, when there is one) must be one
//!   of the loopback names with the served port: `127.0.0.1:PORT`, `localhost:PORT` or
//!   `[::1]:PORT` (the bare names too when the port is 80). A page of another name that resolves
//!   to 127.0.0.1 (DNS rebinding) sends its own name and is refused;
//! - an `Origin`, when the request carries one, must be `http://` and one of those names: another
//!   site's page cannot use the viewer as its back end (the page's own requests carry no
//!   `Origin`, or their own);
//! - the method must be GET or HEAD: the viewer changes nothing, so anything else is 405.
//!
//! The rule applies to every path, the API as much as the page and the files. It does not
//! authenticate: any process of the machine may still connect to the loopback port.

use axum::http::{header, HeaderMap, Method, StatusCode, Uri};

/// Why a request is refused; its `Display` is the body of the refusal.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum Refusal {
    #[error("the request names no host (a Host header is required)")]
    NoHost,
    #[error("the request has {0} Host headers; one is required")]
    SeveralHosts(usize),
    #[error("{what} {found} is not this viewer's address ({expected})")]
    ForeignHost { what: &'static str, found: String, expected: String },
    #[error("a page of origin {found} may not use this viewer (its origin is {expected})")]
    ForeignOrigin { found: String, expected: String },
    #[error("the viewer only reads: {method} is not allowed (GET or HEAD)")]
    Method { method: String },
}

impl Refusal {
    pub fn status(&self) -> StatusCode {
        match self {
            Refusal::NoHost | Refusal::SeveralHosts(_) => StatusCode::BAD_REQUEST,
            Refusal::ForeignHost { .. } | Refusal::ForeignOrigin { .. } => StatusCode::FORBIDDEN,
            Refusal::Method { .. } => StatusCode::METHOD_NOT_ALLOWED,
        }
    }
}

/// The addresses the viewer answers to, for the port it serves on.
#[derive(Clone, Debug)]
pub struct Admission {
    port: u16,
    /// `127.0.0.1:PORT`, `localhost:PORT`, `[::1]:PORT` (and the bare names on port 80),
    /// lower case.
    authorities: Vec<String>,
}

/// The names of the loopback interface a browser may use for the viewer.
const LOOPBACK_NAMES: [&str; 3] = ["127.0.0.1", "localhost", "[::1]"];

/// At most this many characters of a refused value are quoted back.
const QUOTED_CHARS: usize = 80;

impl Admission {
    pub fn for_port(port: u16) -> Admission {
        let mut authorities: Vec<String> = LOOPBACK_NAMES.iter().map(|name| format!("{name}:{port}")).collect();
        if port == 80 {
            authorities.extend(LOOPBACK_NAMES.iter().map(|name| name.to_string()));
        }
        Admission { port, authorities }
    }

    /// Whether the request may be served, or why not.
    pub fn check(&self, method: &Method, uri: &Uri, headers: &HeaderMap) -> Result<(), Refusal> {
        let hosts: Vec<_> = headers.get_all(header::HOST).iter().collect();
        match hosts.len() {
            0 if uri.authority().is_none() => return Err(Refusal::NoHost),
            0 | 1 => {}
            n => return Err(Refusal::SeveralHosts(n)),
        }
        if let Some(host) = hosts.first() {
            let host = String::from_utf8_lossy(host.as_bytes());
            if !self.is_own(&host) {
                return Err(self.foreign_host("Host", &host));
            }
        }
        if let Some(authority) = uri.authority() {
            if uri.scheme_str() != Some("http") || !self.is_own(authority.as_str()) {
                return Err(self.foreign_host("the request target", &uri.to_string()));
            }
        }
        for origin in headers.get_all(header::ORIGIN) {
            let origin = String::from_utf8_lossy(origin.as_bytes());
            let own = origin.strip_prefix("http://").is_some_and(|authority| self.is_own(authority));
            if !own {
                return Err(Refusal::ForeignOrigin { found: quoted(&origin), expected: self.expected("http://") });
            }
        }
        if method != Method::GET && method != Method::HEAD {
            return Err(Refusal::Method { method: quoted(method.as_str()) });
        }
        Ok(())
    }

    fn is_own(&self, authority: &str) -> bool {
        let authority = authority.to_ascii_lowercase();
        self.authorities.contains(&authority)
    }

    fn foreign_host(&self, what: &'static str, found: &str) -> Refusal {
        Refusal::ForeignHost { what, found: quoted(found), expected: self.expected("") }
    }

    /// The addresses with a port, for messages: `127.0.0.1:7878, localhost:7878 or [::1]:7878`.
    fn expected(&self, prefix: &str) -> String {
        let [a, b, c] = LOOPBACK_NAMES.map(|name| format!("{prefix}{name}:{}", self.port));
        format!("{a}, {b} or {c}")
    }
}

/// A value from the request, quoted with its control characters escaped and cut to
/// [`QUOTED_CHARS`], so a refusal never echoes raw bytes.
fn quoted(value: &str) -> String {
    let cut: String = value.chars().take(QUOTED_CHARS).collect();
    let more = if value.chars().count() > QUOTED_CHARS { "…" } else { "" };
    format!("`{}{more}`", cut.escape_debug())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(method: Method, target: &str, headers: &[(&str, &str)]) -> Result<(), Refusal> {
        let mut map = HeaderMap::new();
        for (name, value) in headers {
            map.append(header::HeaderName::from_bytes(name.as_bytes()).unwrap(), value.parse().unwrap());
        }
        Admission::for_port(7878).check(&method, &target.parse().unwrap(), &map)
    }

    fn get(headers: &[(&str, &str)]) -> Result<(), Refusal> {
        request(Method::GET, "/api/state", headers)
    }

    #[test]
    fn the_loopback_names_with_the_served_port_are_admitted() {
        for host in ["127.0.0.1:7878", "localhost:7878", "LocalHost:7878", "[::1]:7878"] {
            assert_eq!(get(&[("host", host)]), Ok(()), "{host}");
            assert_eq!(request(Method::HEAD, "/", &[("host", host)]), Ok(()), "{host}");
        }
    }

    #[test]
    fn another_name_or_port_is_refused_as_foreign() {
        for host in [
            "evil.example.com",
            "evil.example.com:7878",
            "127.0.0.1",
            "127.0.0.1:7879",
            "localhost",
            "localhost.:7878",
            "127.0.0.2:7878",
            "0.0.0.0:7878",
            "user@127.0.0.1:7878",
            "127.0.0.1:7878.evil.example.com",
        ] {
            let refused = get(&[("host", host)]).unwrap_err();
            assert_eq!(refused.status(), StatusCode::FORBIDDEN, "{host}");
            assert!(refused.to_string().contains(host), "{refused}");
            assert!(refused.to_string().contains("127.0.0.1:7878, localhost:7878 or [::1]:7878"), "{refused}");
        }
    }

    #[test]
    fn a_request_without_a_host_or_with_two_is_refused() {
        assert_eq!(get(&[]), Err(Refusal::NoHost));
        assert_eq!(get(&[("host", "127.0.0.1:7878"), ("host", "127.0.0.1:7878")]), Err(Refusal::SeveralHosts(2)));
        assert_eq!(get(&[]).unwrap_err().status(), StatusCode::BAD_REQUEST);
    }

    #[test]
    fn an_absolute_request_target_must_name_the_viewer_too() {
        let own = [("host", "127.0.0.1:7878")];
        assert_eq!(request(Method::GET, "http://localhost:7878/api/state", &own), Ok(()));
        for target in ["http://evil.example.com/api/state", "https://127.0.0.1:7878/api/state"] {
            let refused = request(Method::GET, target, &own).unwrap_err();
            assert_eq!(refused.status(), StatusCode::FORBIDDEN, "{target}");
        }
    }

    #[test]
    fn an_origin_other_than_the_viewers_own_is_refused() {
        let own = ("host", "127.0.0.1:7878");
        for origin in ["http://127.0.0.1:7878", "http://localhost:7878", "http://[::1]:7878"] {
            assert_eq!(get(&[own, ("origin", origin)]), Ok(()), "{origin}");
        }
        for origin in
            ["http://evil.example.com", "http://127.0.0.1:8080", "https://127.0.0.1:7878", "null", "file://", ""]
        {
            let refused = get(&[own, ("origin", origin)]).unwrap_err();
            assert!(matches!(refused, Refusal::ForeignOrigin { .. }), "{origin}: {refused}");
            assert_eq!(refused.status(), StatusCode::FORBIDDEN);
        }
    }

    #[test]
    fn only_get_and_head_are_served() {
        let own = [("host", "127.0.0.1:7878")];
        for method in [Method::POST, Method::PUT, Method::DELETE, Method::PATCH, Method::OPTIONS] {
            let refused = request(method.clone(), "/api/state", &own).unwrap_err();
            assert_eq!(refused.status(), StatusCode::METHOD_NOT_ALLOWED, "{method}");
            assert!(refused.to_string().contains(method.as_str()), "{refused}");
        }
    }

    #[test]
    fn on_port_80_the_bare_names_are_admitted_too() {
        let admission = Admission::for_port(80);
        let host = |h: &str| {
            let mut map = HeaderMap::new();
            map.insert(header::HOST, h.parse().unwrap());
            admission.check(&Method::GET, &"/".parse().unwrap(), &map)
        };
        assert_eq!(host("localhost"), Ok(()));
        assert_eq!(host("127.0.0.1:80"), Ok(()));
        assert!(host("evil.example.com").is_err());
    }

    #[test]
    fn a_refused_value_is_quoted_escaped_and_cut() {
        assert_eq!(quoted("evil\x1b[2J.example"), "`evil\\u{1b}[2J.example`");
        let long = "a".repeat(200);
        assert_eq!(quoted(&long), format!("`{}…`", "a".repeat(QUOTED_CHARS)));
    }
}
