//! `fmuResourceLocation` URIs (FMI 2.0 §2.1.5: "URI according to IETF RFC 3986").
//!
//! Masters send `file:///abs/path` (FMPy, rust-fmi; no trailing slash), `file:/abs/path`,
//! `file://localhost/abs/path`, with or without a trailing slash, percent-encoded (a space is
//! `%20`). These FMUs ship no `resources/`, so the decoded path is only recorded.
//!
//! The path is decoded for the platform the FMU runs on ([`PathStyle::HOST`]):
//! - **Unix**: `file:///tmp/a%20b/resources` is `/tmp/a b/resources`. An empty authority
//!   followed by more slashes (`file:////tmp/x`, as FMU Manipulation Toolbox's containers
//!   write it) is the same local path: POSIX reads leading slashes as one (two only
//!   implementation-defined, and one on Linux and macOS), and Unix has no UNC paths.
//! - **Windows** (RFC 8089 appendix E): `file:///C:/a%20b/resources` is `C:\a b\resources`
//!   (the drive letter after the leading `/`, every `/` turned into `\`); `file://host/share/x`
//!   and `file:////host/share/x` are the UNC path `\\host\share\x`. A path without a drive
//!   letter or a host is not an absolute Windows path and is rejected. Backslashes some
//!   masters leave in the URI (`file:///C:\a`) are accepted as separators.

/// How a decoded `file:` URI path is written on the platform.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathStyle {
    /// `/` separated, rooted at `/`.
    Unix,
    /// `C:\…` or `\\host\share\…`.
    Windows,
}

impl PathStyle {
    /// The style of the platform this FMU binary was built for.
    pub const HOST: PathStyle = if cfg!(windows) {
        PathStyle::Windows
    } else {
        PathStyle::Unix
    };
}

/// The absolute path of a `file:` URI in the host's style ([`file_uri_to_path_in`]).
pub fn file_uri_to_path(uri: &str) -> Result<String, String> {
    file_uri_to_path_in(uri, PathStyle::HOST)
}

/// The absolute path of a `file:` URI written in `style`, percent-decoded, without a
/// trailing separator (except for a root: `/`, `C:\`).
pub fn file_uri_to_path_in(uri: &str, style: PathStyle) -> Result<String, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("\"{uri}\" is not a file: URI"))?;
    // The authority: `file://host/path`; `file:///path` and `file:/path` have none.
    let (host, path) = match rest.strip_prefix("//") {
        Some(after) => match after.find('/') {
            Some(i) => (&after[..i], &after[i..]),
            None => (after, ""),
        },
        None => ("", rest),
    };
    if !path.starts_with('/') {
        return Err(format!("\"{uri}\" has no absolute path"));
    }
    let host = if host.eq_ignore_ascii_case("localhost") {
        ""
    } else {
        host
    };
    let decoded = percent_decode(path).map_err(|e| format!("\"{uri}\" {e}"))?;
    if decoded.contains('\0') {
        return Err(format!("\"{uri}\" decodes to a path with a NUL byte"));
    }
    match style {
        PathStyle::Unix => {
            if !host.is_empty() {
                return Err(format!("\"{uri}\" has an authority other than localhost"));
            }
            let mut p = format!("/{}", decoded.trim_start_matches('/'));
            while p.len() > 1 && p.ends_with('/') {
                p.pop();
            }
            Ok(p)
        }
        PathStyle::Windows => windows_path(uri, host, &decoded),
    }
}

/// The Windows path of the decoded URI path `decoded` (starting with `/`) on `host` ("" for
/// the local machine).
fn windows_path(uri: &str, host: &str, decoded: &str) -> Result<String, String> {
    let normalized = decoded.replace('/', "\\");
    let unc = |host: &str, rest: &str| -> Result<String, String> {
        // `\\host\share[\…]`: a share is required.
        let rest = rest.trim_start_matches('\\');
        if host.is_empty() || rest.is_empty() {
            return Err(format!("\"{uri}\" names no UNC share"));
        }
        Ok(trim_separators(format!("\\\\{host}\\{rest}"), 0))
    };
    if !host.is_empty() {
        return unc(host, &normalized);
    }
    // `file:////host/share`: the UNC host is the path's first segment.
    if let Some(after) = normalized.strip_prefix("\\\\") {
        let (h, rest) = after.split_once('\\').unwrap_or((after, ""));
        return unc(h, rest);
    }
    let local = normalized.strip_prefix('\\').unwrap_or(&normalized);
    let bytes = local.as_bytes();
    let has_drive = bytes.len() >= 2
        && bytes[0].is_ascii_alphabetic()
        && bytes[1] == b':'
        && (bytes.len() == 2 || bytes[2] == b'\\');
    if !has_drive {
        return Err(format!(
            "\"{uri}\" is not an absolute Windows path (no drive letter and no UNC host)"
        ));
    }
    // `C:` alone is the root `C:\`.
    let path = if bytes.len() == 2 {
        format!("{local}\\")
    } else {
        local.to_owned()
    };
    Ok(trim_separators(path, 3))
}

/// `path` without trailing `\`, but never shorter than `keep` bytes (`C:\` stays).
fn trim_separators(mut path: String, keep: usize) -> String {
    while path.len() > keep && path.ends_with('\\') {
        path.pop();
    }
    path
}

/// RFC 3986 percent-decoding to UTF-8.
fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok());
            match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                Some(b) => decoded.push(b),
                None => return Err("has an invalid percent escape".to_owned()),
            }
            i += 3;
        } else {
            decoded.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(decoded).map_err(|_| "does not decode to UTF-8".to_owned())
}

#[cfg(test)]
mod tests {
    use super::{PathStyle, file_uri_to_path_in};

    fn unix(uri: &str) -> Result<String, String> {
        file_uri_to_path_in(uri, PathStyle::Unix)
    }

    fn windows(uri: &str) -> Result<String, String> {
        file_uri_to_path_in(uri, PathStyle::Windows)
    }

    #[test]
    fn unix_accepted_forms() {
        for uri in [
            "file:///tmp/a b/resources",
            "file:///tmp/a%20b/resources",
            "file:///tmp/a%20b/resources/",
            "file:/tmp/a%20b/resources",
            "file:/tmp/a%20b/resources/",
            "file://localhost/tmp/a%20b/resources",
            "file://LOCALHOST/tmp/a%20b/resources/",
        ] {
            assert_eq!(unix(uri).as_deref(), Ok("/tmp/a b/resources"), "{uri}");
        }
        assert_eq!(unix("file:///").as_deref(), Ok("/"));
        // An empty authority and more slashes: the same local path (no UNC on Unix).
        assert_eq!(unix("file:////tmp/x%20y/").as_deref(), Ok("/tmp/x y"));
        assert_eq!(unix("file://///tmp").as_deref(), Ok("/tmp"));
        assert_eq!(unix("file:////").as_deref(), Ok("/"));
        assert_eq!(unix("file:///C:/x%C3%A9").as_deref(), Ok("/C:/xé"));
    }

    #[test]
    fn unix_rejected_forms() {
        for uri in [
            "",
            "/tmp/x",
            "http://host/x",
            "file://otherhost/x",
            "file:x",
            "file://",
            "file:///x%2",
            "file:///x%zz",
            "file:///x%00",
            "file:///%ff",
        ] {
            assert!(unix(uri).is_err(), "{uri}");
        }
    }

    /// RFC 8089 appendix E.2 (DOS and Windows drive letters) and E.3 (UNC), with the
    /// percent-encoding of RFC 3986 §2.1.
    #[test]
    fn windows_accepted_forms() {
        for uri in [
            "file:///C:/Program%20Files/my%20fmu%20%C3%A9/resources",
            "file:///C:/Program%20Files/my%20fmu%20%C3%A9/resources/",
            "file:/C:/Program%20Files/my%20fmu%20%C3%A9/resources",
            "file://localhost/C:/Program%20Files/my%20fmu%20%C3%A9/resources",
            "file:///C:/Program Files/my fmu é/resources",
            "file:///C:\\Program%20Files\\my%20fmu%20%C3%A9\\resources",
        ] {
            assert_eq!(
                windows(uri).as_deref(),
                Ok("C:\\Program Files\\my fmu é\\resources"),
                "{uri}"
            );
        }
        assert_eq!(windows("file:///z:/tmp").as_deref(), Ok("z:\\tmp"));
        assert_eq!(windows("file:///C:/").as_deref(), Ok("C:\\"));
        assert_eq!(windows("file:///C:").as_deref(), Ok("C:\\"));
        for uri in [
            "file://server/share/dir%201/",
            "file:////server/share/dir%201",
        ] {
            assert_eq!(
                windows(uri).as_deref(),
                Ok("\\\\server\\share\\dir 1"),
                "{uri}"
            );
        }
    }

    #[test]
    fn windows_rejected_forms() {
        for uri in [
            "",
            "C:\\x",
            "http://host/C:/x",
            "file:///tmp/x",
            "file:///",
            "file:///1:/x",
            "file:///C:x",
            "file://server",
            "file://server/",
            "file:///C:/x%2",
            "file:///C:/x%00",
        ] {
            assert!(windows(uri).is_err(), "{uri}");
        }
    }
}
