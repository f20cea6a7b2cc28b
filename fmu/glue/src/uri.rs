//! Decoding of fmuResourceLocation: a `file` URI (RFC 8089) to a local path.

use std::path::PathBuf;

/// Why a resource location could not be turned into a path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum UriError {
    /// Not a `file:` URI.
    NotFileScheme {
        /// The location given.
        uri: String,
    },
    /// A `file://host/...` URI with a host other than empty or localhost.
    RemoteHost {
        /// The host.
        host: String,
    },
    /// A `file:` URI whose path is empty or relative (RFC 8089 paths are absolute; a
    /// relative one would be taken from the importer's working directory).
    RelativePath {
        /// The location given.
        uri: String,
    },
    /// A `%` not followed by two hex digits, or bytes that are not UTF-8 after decoding.
    BadEncoding {
        /// The location given.
        uri: String,
    },
}

impl core::fmt::Display for UriError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            UriError::NotFileScheme { uri } => {
                write!(f, "expected a file: URI but was \"{uri}\"")
            }
            UriError::RemoteHost { host } => write!(
                f,
                "expected a local file URI (no host or localhost) but the host was \"{host}\""
            ),
            UriError::RelativePath { uri } => {
                write!(
                    f,
                    "expected an absolute path after file: but \"{uri}\" has none"
                )
            }
            UriError::BadEncoding { uri } => {
                write!(f, "malformed percent-encoding in \"{uri}\"")
            }
        }
    }
}

impl std::error::Error for UriError {}

/// The local path of a resource location: `file:///a/b`, `file:/a/b`,
/// `file://localhost/a/b`, with percent-encoding (`%20`) decoded and a trailing slash
/// removed. A plain absolute path is accepted too (some importers pass one).
pub fn resource_path(uri: &str) -> Result<PathBuf, UriError> {
    if uri.starts_with('/') {
        return Ok(PathBuf::from(trim_slash(&percent_decode(uri)?)));
    }
    let scheme_len = "file:".len();
    if uri.len() < scheme_len || !uri[..scheme_len].eq_ignore_ascii_case("file:") {
        return Err(UriError::NotFileScheme {
            uri: uri.to_owned(),
        });
    }
    let rest = &uri[scheme_len..];
    let path = if let Some(authority_and_path) = rest.strip_prefix("//") {
        let (host, path) = match authority_and_path.find('/') {
            Some(i) => authority_and_path.split_at(i),
            None => (authority_and_path, "/"),
        };
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(UriError::RemoteHost {
                host: host.to_owned(),
            });
        }
        path
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(UriError::RelativePath {
            uri: uri.to_owned(),
        });
    }
    let decoded = percent_decode(path).map_err(|_| UriError::BadEncoding {
        uri: uri.to_owned(),
    })?;
    Ok(PathBuf::from(trim_slash(&decoded)))
}

fn trim_slash(path: &str) -> &str {
    let trimmed = path.trim_end_matches('/');
    if trimmed.is_empty() {
        "/"
    } else {
        trimmed
    }
}

fn percent_decode(text: &str) -> Result<String, UriError> {
    let bad = || UriError::BadEncoding {
        uri: text.to_owned(),
    };
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3).ok_or_else(bad)?;
            let hex = core::str::from_utf8(hex).map_err(|_| bad())?;
            out.push(u8::from_str_radix(hex, 16).map_err(|_| bad())?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| bad())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_the_forms_importers_send() {
        let p = |s| resource_path(s).map(|p| p.to_string_lossy().into_owned());
        assert_eq!(p("file:///tmp/x/resources").unwrap(), "/tmp/x/resources");
        assert_eq!(p("file:///tmp/x/resources/").unwrap(), "/tmp/x/resources");
        assert_eq!(p("file:/tmp/x/resources").unwrap(), "/tmp/x/resources");
        assert_eq!(p("file://localhost/tmp/r").unwrap(), "/tmp/r");
        assert_eq!(p("FILE:///tmp/a%20b/r%C3%A9s").unwrap(), "/tmp/a b/rés");
        assert_eq!(p("/tmp/plain").unwrap(), "/tmp/plain");
    }

    #[test]
    fn refuses_what_is_not_a_local_file() {
        assert!(matches!(
            resource_path("http://example.invalid/r"),
            Err(UriError::NotFileScheme { .. })
        ));
        assert!(matches!(
            resource_path("file://server/share"),
            Err(UriError::RemoteHost { .. })
        ));
        assert!(matches!(
            resource_path("file:///tmp/%2"),
            Err(UriError::BadEncoding { .. })
        ));
        assert!(matches!(
            resource_path("file:///tmp/%zz"),
            Err(UriError::BadEncoding { .. })
        ));
        assert!(matches!(
            resource_path("file:///tmp/%FF"),
            Err(UriError::BadEncoding { .. })
        ));
        assert!(resource_path("").is_err());
    }

    /// A file URI names an absolute path: `file:` alone or with a relative path is refused
    /// as such (before, `file:` gave the root folder and `file:res` a path taken from the
    /// importer's working directory).
    #[test]
    fn issue_15_a_file_uri_without_an_absolute_path_is_refused() {
        for uri in ["file:", "file:resources", "FILE:a/b"] {
            assert!(
                matches!(resource_path(uri), Err(UriError::RelativePath { .. })),
                "{uri}: {:?}",
                resource_path(uri)
            );
        }
        assert!(matches!(
            resource_path("fil"),
            Err(UriError::NotFileScheme { .. })
        ));
        assert_eq!(
            resource_path("file://localhost").unwrap(),
            PathBuf::from("/")
        );
    }
}
