//! The dashboard in a real browser: Debian's Chromium driven over WebDriver (chromedriver,
//! `thirtyfour`) against the real server on an ephemeral port. The whole flow a user takes (token,
//! a solution, the phase explorer against the API, a job watched to the end without a reload, its
//! result, a second job cancelled and deleted), axe-core on every view, the explorer by keyboard
//! alone, and the speeds of the acceptance measured in the page. Screenshots of every view go to
//! `docs/figures/dashboard-*.png`.
//!
//! Without Chromium and chromedriver the tests say so and pass, except under `CI=true`, where a
//! missing browser fails them (`.ci/run` installs both).

use super::service::{Server, TOKEN, workdir};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use thirtyfour::prelude::*;

/// A WebDriver session on a chromedriver of its own, both ended on drop.
struct Browser {
    driver: Option<WebDriver>,
    chromedriver: Child,
    profile: PathBuf,
}

fn on_path(names: &[&str]) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    names.iter().flat_map(|n| std::env::split_paths(&path).map(move |d| d.join(n))).find(|p| p.is_file())
}

impl Browser {
    /// Chromium under chromedriver, headless at 1400 × 1000; `None` (with the reason printed) when
    /// either is missing outside CI.
    async fn start(name: &str) -> Option<Browser> {
        let chromium = on_path(&["chromium", "chromium-browser", "google-chrome"]);
        let chromedriver = on_path(&["chromedriver"]);
        let (Some(chromium), Some(chromedriver)) = (chromium, chromedriver) else {
            let why = "chromium and chromedriver are not on PATH (Debian: apt-get install chromium chromium-driver)";
            assert!(std::env::var("CI").as_deref() != Ok("true"), "CI=true: {why}");
            eprintln!("browser test skipped: {why}");
            return None;
        };
        let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let child = Command::new(&chromedriver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let url = format!("http://127.0.0.1:{port}");
        let deadline = Instant::now() + Duration::from_secs(30);
        while reqwest::get(format!("{url}/status")).await.is_err() {
            assert!(Instant::now() < deadline, "chromedriver did not start on {url}");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        let profile = workdir(&format!("browser-{name}")).join("profile");
        let mut caps = DesiredCapabilities::chrome();
        caps.set_binary(chromium.to_str().unwrap()).unwrap();
        for arg in [
            "--headless=new",
            // as root (CI) Chromium needs these; harmless otherwise
            "--no-sandbox",
            "--disable-dev-shm-usage",
            "--disable-gpu",
            "--window-size=1400,1000",
            // no connections out: this machine's network is closed
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-quic",
            "--no-first-run",
            &format!("--user-data-dir={}", profile.display()),
        ] {
            caps.add_arg(arg).unwrap();
        }
        let driver = WebDriver::new(&url, caps).await.unwrap();
        driver.set_script_timeout(Duration::from_secs(60)).await.unwrap();
        Some(Browser { driver: Some(driver), chromedriver: child, profile })
    }

    fn d(&self) -> &WebDriver {
        self.driver.as_ref().unwrap()
    }

    async fn js(&self, script: &str) -> Value {
        self.d().execute(script, vec![]).await.unwrap().json().clone()
    }

    /// Polls a JavaScript expression until it is truthy and returns its value (a bounded wait,
    /// not a timing assertion).
    async fn until(&self, expression: &str, what: &str) -> Value {
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            let v = self.js(&format!("try {{ return ({expression}); }} catch (e) {{ return null; }}")).await;
            if !(v.is_null() || v == json!(false) || v == json!("") || v == json!(0)) {
                return v;
            }
            if Instant::now() > deadline {
                let page = self.js("return document.querySelector('main').innerText").await;
                panic!("{what}: `{expression}` never held; the page says {page}");
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }

    async fn go(&self, url: &str) {
        self.d().goto(url).await.unwrap();
    }

    async fn hash(&self, hash: &str) {
        self.js(&format!("location.hash = {}; return null", json!(hash))).await;
    }

    async fn id(&self, id: &str) -> WebElement {
        self.d().find(By::Id(id)).await.unwrap_or_else(|e| panic!("#{id}: {e}"))
    }

    async fn css(&self, selector: &str) -> WebElement {
        self.d().find(By::Css(selector)).await.unwrap_or_else(|e| panic!("{selector}: {e}"))
    }

    /// axe-core's serious and critical violations of the page as it stands; none allowed.
    async fn accessible(&self, view: &str) {
        // read once for every view of every test (650 kB)
        static SCRIPT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
        let script = SCRIPT.get_or_init(|| {
            let source = std::fs::read_to_string(data("axe/axe-4.14.1.min.js")).unwrap();
            format!("{source}\nwindow.axe = axe; return null;")
        });
        self.d().execute(script.as_str(), vec![]).await.unwrap();
        let found = self
            .d()
            .execute_async(
                "const done = arguments[arguments.length - 1];
                 window.axe.run(document).then((r) => done(r.violations
                   .filter((v) => v.impact === 'serious' || v.impact === 'critical')
                   .map((v) => ({ id: v.id, impact: v.impact, help: v.help,
                                  nodes: v.nodes.slice(0, 5).map((n) => n.target.join(' ')) }))),
                   (e) => done([{ id: 'axe-error', help: String(e) }]));",
                vec![],
            )
            .await
            .unwrap()
            .json()
            .clone();
        assert_eq!(found, json!([]), "axe on the {view} view");
    }

    /// The whole page (up to 4000 px tall) as `docs/figures/dashboard-{view}.png`.
    async fn screenshot(&self, view: &str) {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/figures");
        std::fs::create_dir_all(&dir).unwrap();
        let tall = self.js("return document.documentElement.scrollHeight").await.as_u64().unwrap_or(1000);
        self.d().set_window_rect(0, 0, 1400, tall.clamp(1000, 4000) as u32).await.unwrap();
        // let the charts settle (their resize observers run after layout)
        tokio::time::sleep(Duration::from_millis(500)).await;
        self.d().screenshot(&dir.join(format!("dashboard-{view}.png"))).await.unwrap();
        self.d().set_window_rect(0, 0, 1400, 1000).await.unwrap();
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        if let Some(driver) = self.driver.take() {
            // a session left open would keep Chromium running; quit it on a runtime of its own
            let _ = std::thread::spawn(move || {
                tokio::runtime::Builder::new_current_thread()
                    .enable_all()
                    .build()
                    .unwrap()
                    .block_on(async { driver.quit().await })
            })
            .join();
        }
        let _ = self.chromedriver.kill();
        let _ = self.chromedriver.wait();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The solution id of the view at `#/solutions/ID` or `#/explore/ID`.
async fn id_in_hash(b: &Browser, prefix: &str) -> String {
    let p = json!(prefix);
    let hash = b
        .until(&format!("location.hash.startsWith({p}) && /^[0-9a-f]+$/.test(location.hash.split('?')[0].slice({p}.length)) && location.hash"), prefix)
        .await;
    hash.as_str().unwrap().split('?').next().unwrap().trim_start_matches(prefix).to_string()
}

#[tokio::test(flavor = "multi_thread")]
async fn dashboard_flow_accessibility_and_keyboard_in_a_real_browser() {
    let Some(b) = Browser::start("flow").await else { return };
    let dir = workdir("browser-flow");
    let server = Server::start(&dir, &["--protect-reads"], Some(TOKEN));

    // the token typed once: before it the data are refused, after it every view reads
    b.go(&server.url("/")).await;
    b.until("document.querySelector('main .error')", "the refusal without a token").await;
    b.id("token").await.send_keys(TOKEN).await.unwrap();
    b.css("#token-form button").await.click().await.unwrap();
    b.until("document.querySelectorAll('main tbody tr').length >= 2", "the cases").await;
    b.accessible("cases").await;
    b.screenshot("cases").await;

    b.css("a[href='#/cases/quad_forward']").await.click().await.unwrap();
    b.until(
        "document.querySelector('main pre') && document.querySelector('main pre').textContent.includes('[vehicle]')",
        "the case file",
    )
    .await;
    b.accessible("case").await;
    b.screenshot("case").await;

    // build the quad on the 20 m grid from the form
    b.css("a[href='#/solutions?case=quad_forward']").await.click().await.unwrap();
    // the form is drawn once the case list has arrived
    b.until("document.getElementById('s-spacing')", "the solution form").await;
    let spacing = b.id("s-spacing").await;
    spacing.clear().await.unwrap();
    spacing.send_keys("20").await.unwrap();
    b.css("main form button[type=submit]").await.click().await.unwrap();
    let solution = id_in_hash(&b, "#/solutions/").await;
    b.until(
        "[...document.querySelectorAll('caption')].some((c) => c.textContent.startsWith('Rotors'))",
        "the trim and rotor tables",
    )
    .await;
    let rotor_rows =
        b.js("return [...document.querySelectorAll('table')][1].querySelectorAll('tbody tr').length").await;
    assert_eq!(rotor_rows, json!(4), "one row per rotor");
    b.accessible("solution").await;
    b.screenshot("solution").await;
    b.hash("#/solutions").await;
    b.until(
        "[...document.querySelectorAll('caption')].some((c) => c.textContent.startsWith('Solutions'))",
        "the solutions list",
    )
    .await;
    b.accessible("solutions").await;
    b.screenshot("solutions").await;

    // the phase explorer, by keyboard alone: tab from the top of the page to rotor 2's slider,
    // every stop with a visible focus ring, then 10 presses of → (0.5° each)
    b.hash(&format!("#/explore/{solution}")).await;
    b.until("document.querySelector('.figures').dataset.sectorMeanDb", "the first evaluation").await;
    let observers = b.until("Number(document.getElementById('x-map').dataset.values)", "the map").await;
    assert_eq!(observers, json!(384), "one value per observer of the 20 m grid");
    b.js("document.activeElement && document.activeElement.blur(); window.scrollTo(0, 0); return null").await;
    let mut stops = Vec::new();
    for _ in 0..60 {
        b.d().action_chain().send_keys(Key::Tab).perform().await.unwrap();
        let stop = b
            .js("const e = document.activeElement, s = getComputedStyle(e);
                 return { id: e.id, tag: e.tagName, label: e.getAttribute('aria-label') || e.textContent.trim().slice(0, 30),
                          ring: s.outlineStyle !== 'none' && parseFloat(s.outlineWidth) >= 2 };")
            .await;
        assert_eq!(stop["ring"], json!(true), "focus visible on {stop}");
        let id = stop["id"].as_str().unwrap().to_string();
        stops.push(id.clone());
        if id == "x-phase-2" {
            break;
        }
    }
    let position = |id: &str| stops.iter().position(|s| s == id);
    assert!(position("x-phase-2").is_some(), "rotor 2's slider reached by Tab: {stops:?}");
    assert!(
        position("token") < position("x-sector") && position("x-sector") < position("x-phase-1"),
        "tab order {stops:?}"
    );
    for _ in 0..10 {
        b.d().action_chain().send_keys(Key::Right).perform().await.unwrap();
    }
    b.until("document.querySelector('.figures').dataset.phases === '0,5,0,0'", "the vector the keys set").await;
    let shown: f64 =
        b.js("return Number(document.querySelector('.figures').dataset.sectorMeanDb)").await.as_f64().unwrap();
    let text = b.id("x-mean").await.text().await.unwrap();
    let body = json!({"grid": "ground", "sector": "front", "phases_deg": [[0.0, 5.0, 0.0, 0.0]]});
    let (status, _, api) =
        Server::send(server.post(&format!("/v1/solutions/{solution}/evaluations")).json(&body)).await;
    assert!(status.is_success(), "{api}");
    let expected = api["results"][0]["sector_mean_oaspl_db"].as_f64().unwrap();
    // the page shows what the API answers for the vector it sent (tolerance: the acceptance's 0.01 dB)
    assert!((shown - expected).abs() <= 0.01, "page {shown} dB, API {expected} dB");
    assert_eq!(text, format!("{expected:.2} dB"));
    // the spectrum of a clicked observer, with its numbers beside it
    b.id("x-map").await.click().await.unwrap();
    let clicked =
        b.until("document.getElementById('x-spectrum').dataset.observer", "the clicked observer's spectrum").await;
    let link = format!("a[download='spectrum-observer-{}.csv']", clicked.as_str().unwrap());
    b.until(&format!("document.querySelector({})", json!(link)), "the spectrum's CSV").await;
    b.accessible("explorer").await;
    b.screenshot("explorer").await;

    // a front-sector job from the form, watched to the end on its page without a reload
    b.hash(&format!("#/jobs?solution={solution}")).await;
    b.until("document.getElementById('j-solution')", "the job form").await;
    b.accessible("jobs").await;
    b.js("window.notReloaded = true; return null").await;
    b.css("main form button[type=submit]").await.click().await.unwrap();
    let job = id_in_hash(&b, "#/jobs/").await;
    let mut seen = Vec::new();
    loop {
        let state = b.until("document.getElementById('job-state') && [document.getElementById('job-state').textContent, document.getElementById('job-progress').value]", "the job's state").await;
        seen.push((state[0].as_str().unwrap().to_string(), state[1].as_f64().unwrap()));
        if seen.last().unwrap().0 == "succeeded" {
            break;
        }
        assert!(seen.len() < 20_000, "the job never succeeded: {:?}", seen.last());
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert_eq!(b.js("return window.notReloaded === true").await, json!(true), "the page reloaded");
    assert!(seen.windows(2).all(|w| w[1].1 >= w[0].1), "progress never goes back: {seen:?}");
    let budget = b.js("return Number(document.getElementById('job-progress').max)").await.as_f64().unwrap();
    assert_eq!(seen.last().unwrap().1, budget, "all the budget spent");
    // the page met the job before its end and followed it there on its own
    assert!(seen[0].0 != "succeeded" && seen[0].1 < budget, "progress advancing: {seen:?}");
    b.until("document.getElementById('job-parallel').querySelector('canvas')", "the parallel coordinates").await;
    b.accessible("job").await;
    b.screenshot("job").await;

    // the result: a value per observer and the difference map, drawn symmetric about 0 dB
    b.id("job-result-link").await.click().await.unwrap();
    b.until("document.querySelector('main').dataset.drawn === 'true'", "the result's maps").await;
    assert_eq!(b.js("return Number(document.getElementById('r-map').dataset.values)").await, observers);
    assert_eq!(b.js("return Number(document.getElementById('r-difference').dataset.values)").await, observers);
    let range = b.js("return document.getElementById('r-difference').dataset.range.split(',').map(Number)").await;
    let (lo, hi) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
    assert!(lo < 0.0 && lo == -hi, "the diverging scale is symmetric about 0 dB: {lo}, {hi}");
    b.accessible("result").await;
    b.screenshot("result").await;

    // a second job, cancelled from its page, then deleted from the list
    b.hash(&format!("#/jobs?solution={solution}")).await;
    b.until("document.getElementById('j-method')", "the job form").await;
    b.js("document.getElementById('j-method').value = 'random'; return null").await;
    b.id("j-budget").await.send_keys("1000000").await.unwrap();
    b.css("main form button[type=submit]").await.click().await.unwrap();
    b.until(&format!("location.hash.startsWith('#/jobs/') && location.hash !== '#/jobs/{job}'"), "the second job")
        .await;
    let second = id_in_hash(&b, "#/jobs/").await;
    b.until(
        "document.getElementById('job-state') && document.getElementById('job-state').textContent === 'running'",
        "the second job running",
    )
    .await;
    b.id("job-cancel").await.click().await.unwrap();
    b.until("document.getElementById('job-state').textContent === 'cancelled'", "the cancel shown").await;
    let (_, _, view) =
        Server::send(server.http.get(server.url(&format!("/v1/jobs/{second}"))).bearer_auth(TOKEN)).await;
    assert_eq!(view["state"], "cancelled", "{view}");
    assert!(view["progress"]["evaluations"].as_i64().unwrap() < 1_000_000, "{view}");
    b.hash("#/jobs").await;
    let delete = format!("button[aria-label='delete job {}']", &second[..12]);
    b.until(&format!("document.querySelector({})", json!(delete)), "the delete button").await;
    b.accessible("jobs").await;
    b.screenshot("jobs").await;
    b.css(&delete).await.click().await.unwrap();
    b.until(&format!("!document.querySelector({})", json!(delete)), "the deleted job gone").await;
    let (status, _, _) =
        Server::send(server.http.get(server.url(&format!("/v1/jobs/{second}"))).bearer_auth(TOKEN)).await;
    assert_eq!(status, reqwest::StatusCode::NOT_FOUND);
}

#[tokio::test(flavor = "multi_thread")]
async fn dashboard_speed_on_the_thesis_grid_and_ten_thousand_trials() {
    let Some(b) = Browser::start("speed").await else { return };
    let dir = workdir("browser-speed");
    let server = Server::start(&dir, &[], None);
    let body = json!({"case": "quad_forward",
        "grids": [{"kind": "ground", "spacing_m": 5.0}, {"kind": "hemisphere", "step_deg": 5.0}]});
    let (status, _, view) = Server::send(server.post("/v1/solutions").json(&body)).await;
    assert!(status.is_success(), "{view}");
    let solution = view["id"].as_str().unwrap().to_string();
    server.until(&format!("/v1/solutions/{solution}"), |v| v["status"] == "ready").await;

    // a slider move to the repainted 5 m map (5551 observers): the evaluation's round trip, the
    // colours and the frame, timed in the page
    b.go(&server.url(&format!("/#/explore/{solution}?sector=front&phases=0,90,-45,-45"))).await;
    b.until("document.querySelector('.figures').dataset.sectorMeanDb", "the first evaluation").await;
    assert_eq!(b.until("Number(document.getElementById('x-map').dataset.values)", "the map").await, json!(5551));
    b.until("document.getElementById('x-hemisphere').querySelector('canvas')", "the hemisphere polar").await;
    b.js("document.getElementById('x-phase-3').focus(); return null").await;
    let mut redraws = Vec::new();
    for k in 0..21 {
        let before = b.js("return document.querySelector('.figures').dataset.phases").await;
        let key = if k % 2 == 0 { Key::Left } else { Key::Right };
        b.d().action_chain().send_keys(key).perform().await.unwrap();
        b.until(&format!("document.querySelector('.figures').dataset.phases !== {before}"), "the redraw").await;
        redraws
            .push(b.js("return Number(document.querySelector('.figures').dataset.redrawMs)").await.as_f64().unwrap());
    }
    eprintln!(
        "measured: slider move to repainted 5 m map (5551 observers), median {:.1} ms, max {:.1} ms over {}",
        median(redraws.clone()),
        redraws.iter().cloned().fold(0.0, f64::max),
        redraws.len()
    );
    b.screenshot("explorer-thesis-grid").await;

    // a job of 10 000 trials: its page loads them, draws both charts and the table, then pages
    let body = json!({"solution_id": solution, "sector": "front", "method": "random", "budget": 10000, "seed": 0});
    let job = server.submit(body).await;
    server.until(&format!("/v1/jobs/{job}"), |v| v["state"] == "succeeded").await;
    b.hash(&format!("#/jobs/{job}")).await;
    b.until("document.querySelector('main').dataset.trials === '10000'", "the 10 000 trials").await;
    let load = b.js("return Number(document.querySelector('main').dataset.updateMs)").await.as_f64().unwrap();
    let page = b
        .d()
        .execute_async(
            "const done = arguments[arguments.length - 1];
             const older = [...document.querySelectorAll('#job-trials button')].find((x) => x.textContent === 'Older');
             const t0 = performance.now();
             older.click();
             requestAnimationFrame(() => requestAnimationFrame(() => done(performance.now() - t0)));",
            vec![],
        )
        .await
        .unwrap()
        .json()
        .as_f64()
        .unwrap();
    assert!(
        b.js("return document.querySelector('#job-trials').textContent.includes('page 2 of 400')").await == json!(true)
    );
    eprintln!("measured: job page with 10 000 trials: loaded and drawn in {load:.0} ms, a table page in {page:.1} ms");
    b.screenshot("job-10000-trials").await;
}
