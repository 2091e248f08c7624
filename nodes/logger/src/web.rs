//! rerun's web viewer, for a page that braco serves itself (`braco teach`).
//!
//! The viewer is rerun's own, the version of the SDK (0.36.3), prebuilt: the crate
//! `re_web_viewer_server` carries its `.wasm` and `.js`, so nothing is compiled to wasm here
//! and nothing is fetched at run time. Two things in it reach the internet, which a lab
//! network often does not: its `index.html` asks Google's font servers for a font (taken
//! out; the browser's own sans-serif serves), and the wasm build reports usage to
//! `tel.rerun.io` with no way to turn it off (rerun's web analytics have no opt-out). A
//! guard put in front of the page's `fetch` answers every request for another host itself
//! (an empty `204`), so the viewer's requests stay on the machine that serves it.
//!
//! The page connects to a recording served over gRPC ([`crate::Serve`]) with
//! `?url=rerun%2Bhttp%3A%2F%2FHOST%3APORT%2Fproxy`.

/// One file of the viewer, served under a folder of the caller's choosing.
#[derive(Debug, Clone)]
pub struct ViewerFile {
    /// The file's name, relative to the viewer's folder (`index.html`, `re_viewer_bg.wasm`).
    pub name: &'static str,
    /// Its `Content-Type`.
    pub content_type: &'static str,
    /// Its bytes.
    pub bytes: Vec<u8>,
}

/// rerun's web viewer could not be loaded from the build.
#[derive(Debug, thiserror::Error)]
#[error("rerun's web viewer: {0}")]
pub struct ViewerMissing(#[source] re_web_viewer_server::WebViewerDataError);

/// The viewer's files, `index.html` first.
pub fn viewer_files() -> Result<Vec<ViewerFile>, ViewerMissing> {
    let data = re_web_viewer_server::WebViewerData::load(None).map_err(ViewerMissing)?;
    let file = |name, content_type, bytes: &[u8]| ViewerFile { name, content_type, bytes: bytes.to_vec() };
    Ok(vec![
        file("index.html", "text/html; charset=utf-8", &offline_index(data.index_html())),
        file("re_viewer.js", "text/javascript; charset=utf-8", data.viewer_js()),
        file("re_viewer_bg.wasm", "application/wasm", data.viewer_wasm()),
        file("favicon.ico", "image/x-icon", data.favicon()),
        file("apple-touch-icon.png", "image/png", data.apple_touch_icon()),
        file("sw.js", "text/javascript; charset=utf-8", data.sw_js()),
        file("signed-in", "text/html; charset=utf-8", data.signed_in_html()),
        file("signed-out", "text/html; charset=utf-8", data.signed_out_html()),
    ])
}

/// The viewer's `index.html` without the `<link>` elements that reach Google's font servers.
fn offline_index(html: &[u8]) -> Vec<u8> {
    let text = String::from_utf8_lossy(html);
    let mut out = String::with_capacity(text.len());
    let mut rest = text.as_ref();
    while let Some(at) = rest.find("<link") {
        let Some(len) = rest[at..].find('>') else { break };
        let element = &rest[at..at + len + 1];
        // Up to the element, without the indentation before it when it is dropped.
        let before = &rest[..at];
        if element.contains("fonts.googleapis.com") || element.contains("fonts.gstatic.com") {
            out.push_str(before.trim_end_matches([' ', '\t']));
            rest = rest[at + len + 1..].strip_prefix('\n').unwrap_or(&rest[at + len + 1..]);
        } else {
            out.push_str(before);
            out.push_str(element);
            rest = &rest[at + len + 1..];
        }
    }
    out.push_str(rest);
    out.replacen("<head>", &format!("<head>\n{FETCH_GUARD}"), 1).into_bytes()
}

/// Put first in the viewer's `<head>`: requests for another host than the page's (any port:
/// the recording's gRPC server is the next one) are answered here, not sent.
const FETCH_GUARD: &str = r#"    <script>
      // braco: the viewer's requests stay on the machine that serves it (see braco-logger's web.rs).
      (function () {
        const send = window.fetch.bind(window);
        window.fetch = function (input, init) {
          try {
            const url = new URL(typeof input === "string" || input instanceof URL ? input : input.url, location.href);
            if (url.hostname !== location.hostname) return Promise.resolve(new Response(null, { status: 204 }));
          } catch (e) {}
          return send(input, init);
        };
      })();
    </script>"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_viewer_page_asks_nothing_of_the_internet() {
        let files = viewer_files().expect("the viewer is built in");
        let index = String::from_utf8(files[0].bytes.clone()).unwrap();
        assert!(!index.contains("fonts.googleapis.com") && !index.contains("fonts.gstatic.com"), "{index}");
        // Still the viewer: it loads its script and starts the app.
        assert!(index.contains("re_viewer.js") && index.contains("wasm_bindgen"));
        assert!(index.contains("<title>Rerun Viewer</title>"));
        // The guard comes before the viewer's own script.
        assert!(index.find("window.fetch = function").unwrap() < index.find("re_viewer.js").unwrap());
        assert!(files.iter().any(|f| f.name == "re_viewer_bg.wasm" && f.bytes.starts_with(b"\0asm")));
    }
}
