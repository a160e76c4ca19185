//! The web dashboard, served by the same binary with no build step and no network at run time:
//! plain ES modules and one plotting library (Apache ECharts 6, Apache-2.0, vendored with its
//! licence and notice), embedded with `include_bytes!`. The page is `/`; every asset lives under
//! `/ui/{version}/`, so a new release never meets a stale cache and the assets can be cached for
//! good. Every response carries a `Content-Security-Policy` with scripts, styles and connections
//! from this origin only (no inline script or style, no `eval`).
//!
//! Written by hand rather than with `tower-http`'s `ServeDir`: the assets are compiled in (one
//! file to deploy) and the version in the path is checked, which a directory server does not do.

use super::AppState;
use axum::Router;
use axum::extract::Path;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;

/// The release the asset paths carry.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The policy of every dashboard response. `img-src data: blob:` lets charts be saved as PNG;
/// `style-src 'self'` keeps inline style attributes out, so the charts' tooltips are drawn on
/// their canvas (`renderMode: 'richText'`).
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'none'; script-src 'self'; style-src 'self'; \
     img-src 'self' data: blob:; connect-src 'self'; font-src 'self'; base-uri 'none'; form-action 'self'; \
     frame-ancestors 'none'";

/// An embedded file: its name under `/ui/{version}/`, media type and bytes.
struct Asset {
    name: &'static str,
    media_type: &'static str,
    body: &'static [u8],
}

const JS: &str = "text/javascript; charset=utf-8";
const TEXT: &str = "text/plain; charset=utf-8";

static ASSETS: &[Asset] = &[
    Asset { name: "app.js", media_type: JS, body: include_bytes!("app.js") },
    Asset { name: "api.js", media_type: JS, body: include_bytes!("api.js") },
    Asset { name: "views.js", media_type: JS, body: include_bytes!("views.js") },
    Asset { name: "charts.js", media_type: JS, body: include_bytes!("charts.js") },
    Asset { name: "style.css", media_type: "text/css; charset=utf-8", body: include_bytes!("style.css") },
    Asset { name: "vendor/echarts.js", media_type: JS, body: include_bytes!("vendor/echarts-6.1.0.esm.min.js") },
    Asset { name: "vendor/ECHARTS-LICENSE", media_type: TEXT, body: include_bytes!("vendor/ECHARTS-LICENSE") },
    Asset { name: "vendor/ECHARTS-LICENSE-d3", media_type: TEXT, body: include_bytes!("vendor/ECHARTS-LICENSE-d3") },
    Asset { name: "vendor/ECHARTS-NOTICE", media_type: TEXT, body: include_bytes!("vendor/ECHARTS-NOTICE") },
];

/// `/` and `/ui/{version}/{file}`: public even with `--protect-reads` (the data stay behind the token).
pub fn router() -> Router<AppState> {
    Router::new().route("/", get(index)).route("/ui/{version}/{*file}", get(asset))
}

/// Whether `path` is the dashboard's (served without a token).
pub fn is_ui_path(path: &str) -> bool {
    path == "/" || path.starts_with("/ui/")
}

fn secured(mut response: Response, cache: &'static str) -> Response {
    let headers = response.headers_mut();
    headers.insert(header::CONTENT_SECURITY_POLICY, HeaderValue::from_static(CONTENT_SECURITY_POLICY));
    headers.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
    headers.insert(header::REFERRER_POLICY, HeaderValue::from_static("no-referrer"));
    headers.insert(header::CACHE_CONTROL, HeaderValue::from_static(cache));
    response
}

/// The page: the template with this release's asset paths.
async fn index() -> Response {
    let page = include_str!("index.html").replace("{{version}}", VERSION);
    let response = ([(header::CONTENT_TYPE, HeaderValue::from_static("text/html; charset=utf-8"))], page);
    secured(response.into_response(), "no-cache")
}

async fn asset(Path((version, file)): Path<(String, String)>) -> Response {
    let found = ASSETS.iter().find(|a| a.name == file).filter(|_| version == VERSION);
    match found {
        Some(a) => {
            let response = ([(header::CONTENT_TYPE, HeaderValue::from_static(a.media_type))], a.body);
            secured(response.into_response(), "public, max-age=31536000, immutable")
        }
        None => {
            let detail = if version == VERSION {
                format!("no dashboard asset `{file}`")
            } else {
                format!("dashboard assets are at /ui/{VERSION}/, not /ui/{version}/")
            };
            let problem = super::error::AppError::new(super::error::ErrorClass::NotFound, detail).into_response();
            secured((StatusCode::NOT_FOUND, problem).into_response(), "no-cache")
        }
    }
}
