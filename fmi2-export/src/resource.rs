//! `fmuResourceLocation` URIs (FMI 2.0 §2.1.5: "URI according to IETF RFC 3986").
//!
//! Masters send `file:///abs/path` (FMPy, rust-fmi; no trailing slash), `file:/abs/path`,
//! `file://localhost/abs/path`, with or without a trailing slash, percent-encoded (a space is
//! `%20`). These FMUs ship no `resources/`, so the decoded path is only recorded.

/// The absolute path of a `file:` URI, percent-decoded, without a trailing slash.
pub fn file_uri_to_path(uri: &str) -> Result<String, String> {
    let rest = if let Some(r) = uri.strip_prefix("file://localhost/") {
        r
    } else if let Some(r) = uri.strip_prefix("file:///") {
        r
    } else if let Some(r) = uri.strip_prefix("file:/") {
        if r.starts_with('/') {
            return Err(format!("\"{uri}\" has an authority other than localhost"));
        }
        r
    } else {
        return Err(format!("\"{uri}\" is not a file: URI"));
    };
    let mut decoded = Vec::with_capacity(rest.len() + 1);
    decoded.push(b'/');
    let bytes = rest.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok());
            match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                Some(b) => decoded.push(b),
                None => return Err(format!("\"{uri}\" has an invalid percent escape")),
            }
            i += 3;
        } else {
            decoded.push(bytes[i]);
            i += 1;
        }
    }
    let mut path =
        String::from_utf8(decoded).map_err(|_| format!("\"{uri}\" does not decode to UTF-8"))?;
    while path.len() > 1 && path.ends_with('/') {
        path.pop();
    }
    if path.contains('\0') {
        return Err(format!("\"{uri}\" decodes to a path with a NUL byte"));
    }
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::file_uri_to_path;

    #[test]
    fn accepted_forms() {
        for uri in [
            "file:///tmp/a b/resources",
            "file:///tmp/a%20b/resources",
            "file:///tmp/a%20b/resources/",
            "file:/tmp/a%20b/resources",
            "file:/tmp/a%20b/resources/",
            "file://localhost/tmp/a%20b/resources",
            "file://localhost/tmp/a%20b/resources/",
        ] {
            assert_eq!(
                file_uri_to_path(uri).as_deref(),
                Ok("/tmp/a b/resources"),
                "{uri}"
            );
        }
        assert_eq!(file_uri_to_path("file:///").as_deref(), Ok("/"));
        assert_eq!(
            file_uri_to_path("file:///C:/x%C3%A9").as_deref(),
            Ok("/C:/xé")
        );
    }

    #[test]
    fn rejected_forms() {
        for uri in [
            "",
            "/tmp/x",
            "http://host/x",
            "file://otherhost/x",
            "file:///x%2",
            "file:///x%zz",
            "file:///x%00",
            "file:///%ff",
        ] {
            assert!(file_uri_to_path(uri).is_err(), "{uri}");
        }
    }
}
