//! A headless Chromium driven over the DevTools protocol on a pipe (`--remote-debugging-pipe`:
//! NUL-terminated JSON, commands read from fd 3, answers and events written to fd 4), with
//! serde_json only: no driver crate, no port, no network. `/bin/sh` gives the browser our
//! pipes as fds 3 and 4 (`exec chromium ... 3<&0 4>&1`), so no unsafe code is needed.
//!
//! The browser is Debian's `chromium` (or `$CHROMIUM`); where none is installed the tests
//! that need one skip with a message (`.ci/run` installs it when it can).
#![allow(dead_code)]

use serde_json::{json, Value};
use std::io::{BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// How long one command may take.
const CALL_TIMEOUT: Duration = Duration::from_secs(90);

/// The browser binary: `$CHROMIUM`, else `chromium` or `chromium-browser` on the PATH.
pub fn chromium() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("CHROMIUM") {
        return Some(PathBuf::from(path));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| ["chromium", "chromium-browser"].map(|name| dir.join(name)))
        .find(|p| p.is_file())
}

/// A running browser and what it has said so far.
pub struct Browser {
    child: Child,
    commands: ChildStdin,
    answers: Receiver<Value>,
    next_id: u64,
    /// Every event received (method and params), in order.
    pub events: Vec<Value>,
    stderr_log: PathBuf,
    _profile: tempfile::TempDir,
}

/// A page (a target attached in flat mode) of the browser.
pub struct Page {
    /// Its DevTools session.
    pub session: String,
}

impl Browser {
    /// Starts `binary` headless, without a GPU, with a fresh profile and no background
    /// networking of its own.
    pub fn launch(binary: &Path) -> Browser {
        let profile = tempfile::tempdir().unwrap();
        let stderr_log = profile.path().join("chromium-stderr.log");
        let user_data = profile.path().join("profile");
        let mut child = Command::new("/bin/sh")
            .arg("-c")
            .arg(r#"exec "$0" "$@" 3<&0 4>&1 </dev/null >/dev/null"#)
            .arg(binary)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-default-apps",
                "--disable-extensions",
                "--no-first-run",
                "--no-default-browser-check",
                "--mute-audio",
                "--hide-scrollbars",
                "--enable-logging=stderr",
                "--v=0",
                "--remote-debugging-pipe",
            ])
            .arg(format!("--user-data-dir={}", user_data.display()))
            .arg("about:blank")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(&stderr_log).unwrap())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {}: {e}", binary.display()));
        let commands = child.stdin.take().unwrap();
        let out = child.stdout.take().unwrap();
        let (send, answers) = channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(out);
            let mut message = Vec::new();
            let mut byte = [0u8; 65536];
            loop {
                let n = match reader.read(&mut byte) {
                    Ok(0) | Err(_) => return,
                    Ok(n) => n,
                };
                for &b in &byte[..n] {
                    if b == 0 {
                        let value: Value = serde_json::from_slice(&message).unwrap_or(Value::Null);
                        message.clear();
                        if send.send(value).is_err() {
                            return;
                        }
                    } else {
                        message.push(b);
                    }
                }
            }
        });
        Browser {
            child,
            commands,
            answers,
            next_id: 0,
            events: Vec::new(),
            stderr_log,
            _profile: profile,
        }
    }

    /// The browser's standard error so far (for failure messages).
    pub fn stderr(&self) -> String {
        std::fs::read_to_string(&self.stderr_log).unwrap_or_default()
    }

    /// Sends `method` (to `session`, or the browser) and waits for its answer.
    pub fn call(&mut self, session: Option<&str>, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut message = json!({ "id": id, "method": method, "params": params });
        if let Some(s) = session {
            message["sessionId"] = json!(s);
        }
        let mut bytes = serde_json::to_vec(&message).unwrap();
        bytes.push(0);
        if let Err(e) = self.commands.write_all(&bytes) {
            panic!(
                "{method}: the browser stopped reading ({e}):\n{}",
                self.stderr()
            );
        }
        let deadline = Instant::now() + CALL_TIMEOUT;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.answers.recv_timeout(left) {
                Ok(m) if m["id"] == json!(id) => {
                    if let Some(e) = m.get("error") {
                        panic!("{method}: {e}");
                    }
                    return m["result"].clone();
                }
                Ok(m) => self.events.push(m),
                Err(RecvTimeoutError::Timeout) => {
                    panic!(
                        "{method}: no answer in {CALL_TIMEOUT:?}:\n{}",
                        self.stderr()
                    )
                }
                Err(RecvTimeoutError::Disconnected) => {
                    panic!("{method}: the browser is gone:\n{}", self.stderr())
                }
            }
        }
    }

    /// A new page of `width` x `height` CSS pixels, its console, log and network watched,
    /// navigated to `url`.
    pub fn open(&mut self, url: &str, width: u32, height: u32) -> Page {
        let target = self.call(None, "Target.createTarget", json!({ "url": "about:blank" }));
        let attached = self.call(
            None,
            "Target.attachToTarget",
            json!({ "targetId": target["targetId"], "flatten": true }),
        );
        let session = attached["sessionId"].as_str().unwrap().to_string();
        for domain in [
            "Runtime.enable",
            "Log.enable",
            "Network.enable",
            "Page.enable",
        ] {
            self.call(Some(&session), domain, json!({}));
        }
        self.call(
            Some(&session),
            "Emulation.setDeviceMetricsOverride",
            json!({ "width": width, "height": height, "deviceScaleFactor": 1, "mobile": false }),
        );
        self.call(Some(&session), "Page.navigate", json!({ "url": url }));
        Page { session }
    }

    /// Evaluates `expression` in the page (awaiting a promise) and returns its value.
    pub fn eval(&mut self, page: &Page, expression: &str) -> Value {
        let r = self.call(
            Some(&page.session),
            "Runtime.evaluate",
            json!({ "expression": expression, "awaitPromise": true, "returnByValue": true }),
        );
        if let Some(e) = r.get("exceptionDetails") {
            panic!("{expression}: {e}");
        }
        r["result"]["value"].clone()
    }

    /// A left-button drag from `from` to `to` (viewport CSS pixels), in `steps` moves.
    pub fn drag(&mut self, page: &Page, from: (f64, f64), to: (f64, f64), steps: usize) {
        let s = Some(page.session.as_str());
        let mouse = |kind: &str, (x, y): (f64, f64), buttons: u32| json!({ "type": kind, "x": x, "y": y, "button": "left", "buttons": buttons, "clickCount": 1 });
        self.call(
            s,
            "Input.dispatchMouseEvent",
            json!({ "type": "mouseMoved", "x": from.0, "y": from.1 }),
        );
        self.call(
            s,
            "Input.dispatchMouseEvent",
            mouse("mousePressed", from, 1),
        );
        for k in 1..=steps {
            let f = k as f64 / steps as f64;
            let at = (from.0 + (to.0 - from.0) * f, from.1 + (to.1 - from.1) * f);
            self.call(s, "Input.dispatchMouseEvent", mouse("mouseMoved", at, 1));
        }
        self.call(s, "Input.dispatchMouseEvent", mouse("mouseReleased", to, 0));
    }

    /// A PNG of the whole page.
    pub fn screenshot(&mut self, page: &Page) -> Vec<u8> {
        use base64::Engine;
        let r = self.call(
            Some(&page.session),
            "Page.captureScreenshot",
            json!({ "format": "png", "captureBeyondViewport": true }),
        );
        base64::engine::general_purpose::STANDARD
            .decode(r["data"].as_str().unwrap())
            .unwrap()
    }

    /// The events of `method` received so far.
    pub fn events_of(&self, method: &str) -> Vec<&Value> {
        self.events
            .iter()
            .filter(|e| e["method"] == json!(method))
            .collect()
    }

    /// Reads the events that arrived since the last command.
    pub fn drain(&mut self) {
        while let Ok(m) = self.answers.try_recv() {
            self.events.push(m);
        }
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        // Ask it to close (its renderers and helpers go with it), then make sure.
        self.next_id += 1;
        let close = json!({ "id": self.next_id, "method": "Browser.close", "params": {} });
        let mut bytes = serde_json::to_vec(&close).unwrap_or_default();
        bytes.push(0);
        let _ = self.commands.write_all(&bytes);
        let deadline = Instant::now() + Duration::from_secs(10);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
