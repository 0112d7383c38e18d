//! `fmuResourceLocation` URIs: FMI 2.0.4 §2.1.5 requires "a URI according to the IETF RFC
//! 3986 syntax", here a `file:` URI (RFC 8089) of an absolute path.

/// Whether RFC 3986 lets `b` stand unencoded in the path of our `file:` URIs: the unreserved
/// characters (`ALPHA / DIGIT / "-" / "." / "_" / "~"`, §2.3) and the two delimiters kept on
/// purpose, `/` (segments) and `:` (a Windows drive letter, allowed in `pchar`, §3.3).
fn unencoded(b: u8) -> bool {
    b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~' | b'/' | b':')
}

/// Percent-encodes every byte of `s`'s UTF-8 outside [`unencoded`] as `%XX` (upper-case hex,
/// RFC 3986 §2.1): a space is `%20`, `é` is `%C3%A9`, `%` itself `%25`.
pub(crate) fn percent_encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for &b in s.as_bytes() {
        if unencoded(b) {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// The URI path of an absolute native path: on Linux the path itself (`/tmp/x`); on
/// Windows a drive path `C:\x\y` (or its verbatim form `\\?\C:\x\y`) becomes `/C:/x/y`
/// (RFC 8089 Appendix E.2). Anything else (relative, UNC) is an error.
fn uri_path(path: &str, windows: bool) -> Result<String, String> {
    if !windows {
        return if path.starts_with('/') {
            Ok(path.to_owned())
        } else {
            Err(format!("`{path}` is not an absolute path"))
        };
    }
    let p = path.strip_prefix(r"\\?\").unwrap_or(path);
    let b = p.as_bytes();
    let drive = b.len() >= 3 && b[0].is_ascii_alphabetic() && b[1] == b':';
    if !drive || !matches!(b[2], b'\\' | b'/') {
        return Err(format!("`{path}` is not an absolute drive path (C:\\...)"));
    }
    Ok(format!("/{}", p.replace('\\', "/")))
}

/// The `file:` URI of the absolute native path `path` with the given authority (`""` gives
/// `file:///…`, `"localhost"` gives `file://localhost/…`), percent-encoded by
/// [`percent_encode`]. `windows` selects the Windows path syntax.
pub(crate) fn file_uri(path: &str, windows: bool, authority: &str) -> Result<String, String> {
    Ok(format!(
        "file://{authority}{}",
        percent_encode(&uri_path(path, windows)?)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encodes_everything_but_unreserved_slash_and_colon() {
        assert_eq!(percent_encode("/tmp/a b"), "/tmp/a%20b");
        assert_eq!(percent_encode("é"), "%C3%A9");
        assert_eq!(percent_encode("100%"), "100%25");
        assert_eq!(percent_encode("AZaz09-._~/:"), "AZaz09-._~/:");
        assert_eq!(
            percent_encode("#?[]@!$&'()*+,;="),
            "%23%3F%5B%5D%40%21%24%26%27%28%29%2A%2B%2C%3B%3D"
        );
        assert_eq!(percent_encode("\\"), "%5C");
    }

    #[test]
    fn linux_paths() {
        assert_eq!(
            file_uri("/tmp/scara abi é x/resources", false, "").as_deref(),
            Ok("file:///tmp/scara%20abi%20%C3%A9%20x/resources")
        );
        assert_eq!(
            file_uri("/tmp/r", false, "localhost").as_deref(),
            Ok("file://localhost/tmp/r")
        );
        assert!(file_uri("tmp/r", false, "").is_err());
        // A backslash is an ordinary file-name character on Linux.
        assert_eq!(file_uri("/a\\b", false, "").as_deref(), Ok("file:///a%5Cb"));
    }

    #[test]
    fn windows_paths() {
        assert_eq!(
            file_uri(r"C:\a b\scara abi é x\resources", true, "").as_deref(),
            Ok("file:///C:/a%20b/scara%20abi%20%C3%A9%20x/resources")
        );
        assert_eq!(
            file_uri(r"\\?\C:\a b", true, "localhost").as_deref(),
            Ok("file://localhost/C:/a%20b")
        );
        assert_eq!(file_uri("d:/x", true, "").as_deref(), Ok("file:///d:/x"));
        for bad in [r"\\server\share\x", r"a\b", "C:", "C:x", "/tmp/x"] {
            assert!(file_uri(bad, true, "").is_err(), "{bad}");
        }
    }
}
