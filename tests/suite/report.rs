//! The handout (`ddpp report`, the page's "Download report"; src/figures/report.rs): the file is
//! parsed (a small tokenizer below, no grep for fixed strings) and its numbers are checked
//! against the run, the paper's printed Table 2, the Monte Carlo and the validation computed
//! here. The browser test (tests/e2e/report.mjs) compares the page's report with `ddpp report`'s.

use ddpp::figures::report::{build, ReportRequest};
use ddpp::Config;

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

/// One start tag: its name and attributes (values unescaped).
#[derive(Debug, Clone)]
struct Tag {
    name: String,
    attrs: Vec<(String, String)>,
}

impl Tag {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
}

/// The tokens of an HTML text.
#[derive(Debug, Clone)]
enum Token {
    Start(Tag),
    End(String),
    Text(String),
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"").replace("&#39;", "'").replace("&amp;", "&")
}

/// Splits HTML into start tags (with their double-quoted or bare attributes), end tags and
/// text; comments, the doctype and the content of `<style>` are skipped. Panics on a tag that
/// does not close, which a well-formed report never has.
fn tokens(html: &str) -> Vec<Token> {
    let mut out = Vec::new();
    let mut rest = html;
    while !rest.is_empty() {
        match rest.find('<') {
            Some(0) => {
                let end = rest.find('>').expect("a tag that does not close");
                let inner = &rest[1..end];
                rest = &rest[end + 1..];
                if inner.starts_with('!') {
                    continue;
                }
                if let Some(name) = inner.strip_prefix('/') {
                    out.push(Token::End(name.trim().to_ascii_lowercase()));
                    continue;
                }
                let inner = inner.trim_end_matches('/');
                let name_end = inner.find(|c: char| c.is_whitespace()).unwrap_or(inner.len());
                let name = inner[..name_end].to_ascii_lowercase();
                let mut attrs = Vec::new();
                let mut a = inner[name_end..].trim_start();
                while !a.is_empty() {
                    let key_end = a.find(|c: char| c == '=' || c.is_whitespace()).unwrap_or(a.len());
                    let key = a[..key_end].to_ascii_lowercase();
                    a = a[key_end..].trim_start();
                    if let Some(v) = a.strip_prefix('=') {
                        let v = v.trim_start();
                        if let Some(q) = v.strip_prefix('"') {
                            let close = q.find('"').expect("an attribute that does not close");
                            attrs.push((key, unescape(&q[..close])));
                            a = q[close + 1..].trim_start();
                        } else {
                            let e = v.find(char::is_whitespace).unwrap_or(v.len());
                            attrs.push((key, unescape(&v[..e])));
                            a = v[e..].trim_start();
                        }
                    } else {
                        attrs.push((key, String::new()));
                    }
                }
                let style = name == "style";
                out.push(Token::Start(Tag { name, attrs }));
                if style {
                    let close = rest.find("</style>").expect("style closes");
                    rest = &rest[close..];
                }
            }
            Some(i) => {
                out.push(Token::Text(unescape(&rest[..i])));
                rest = &rest[i..];
            }
            None => {
                out.push(Token::Text(unescape(rest)));
                rest = "";
            }
        }
    }
    out
}

/// A table cell: the table's id, the cell's attributes and its text.
#[derive(Debug, Clone)]
struct Cell {
    table: String,
    tag: Tag,
    text: String,
}

/// Every `<td>` with the id of the table around it.
fn cells(html: &str) -> Vec<Cell> {
    let mut out = Vec::new();
    let mut table = String::new();
    let mut open: Option<Cell> = None;
    for t in tokens(html) {
        match t {
            Token::Start(tag) if tag.name == "table" => table = tag.attr("id").unwrap_or("").to_string(),
            Token::Start(tag) if tag.name == "td" => open = Some(Cell { table: table.clone(), tag, text: String::new() }),
            Token::Text(s) => {
                if let Some(c) = &mut open {
                    c.text.push_str(&s);
                }
            }
            Token::End(name) if name == "td" => out.extend(open.take()),
            _ => {}
        }
    }
    out
}

/// The ids of the `<section>`s, in order.
fn sections(html: &str) -> Vec<String> {
    tokens(html)
        .into_iter()
        .filter_map(|t| match t {
            Token::Start(tag) if tag.name == "section" => tag.attr("id").map(str::to_string),
            _ => None,
        })
        .collect()
}

/// The value of the cell of `table` at column `col` and metric `metric`.
fn value(cells: &[Cell], table: &str, col: &str, metric: &str) -> f64 {
    let c = cells
        .iter()
        .find(|c| c.table == table && c.tag.attr("data-col") == Some(col) && c.tag.attr("data-metric") == Some(metric))
        .unwrap_or_else(|| panic!("no cell {table} {col} {metric}"));
    c.tag.attr("data-value").unwrap_or_else(|| panic!("cell {table} {col} {metric} has no value")).parse().unwrap()
}

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-300), "{what}: {a} against {b}");
}

fn default_report() -> String {
    build(&ReportRequest::new(Config::default())).unwrap()
}

#[test]
fn the_default_report_holds_table_2_with_the_paper_s_values_and_the_run_s_numbers() {
    let html = default_report();
    assert_eq!(sections(&html), ["setting", "table2", "figures", "diagnostics"]);
    let cells = cells(&html);
    // The printed Table 2 (Shwe & Yamamoto 2017, Table 2), a few cells read off the paper.
    for (col, metric, printed) in [("initial", "dlAd1", 0.2426), ("initial", "dG1", 42.333), ("b", "dA1", 36.295), ("c", "dG1", 44.718), ("d", "dlAd1", 0.0466), ("d", "dG1", 29.324), ("e", "dlAd1", 1.2530), ("a", "dG2", 0.0002)] {
        close(value(&cells, "table2-paper", col, metric), printed, &format!("paper ({col}) {metric}"));
    }
    assert_eq!(cells.iter().filter(|c| c.table == "table2-paper").count(), 60);
    // The defaults are column (d): the run's table carries the paper's (d) beside it.
    close(value(&cells, "table2-run", "paper", "dlAd1"), 0.0466, "paper column (d) dlAd1");
    close(value(&cells, "table2-run", "paper", "dB2"), 0.0002, "paper column (d) dB2");
    // The computed values are the run's (the JSON report's), for every solve and metric.
    let run = serde_json::to_value(ddpp::run(&Config::default()).unwrap()).unwrap();
    let fields = ["poleError", "aError", "bError", "modelPoleError", "impulseError"];
    let keys = ["dlAd", "dA", "dB", "dlA", "dG"];
    let mut checked = 0;
    for s in 0..2 {
        let sub = &run["subsystems"][s];
        for (k, f) in fields.iter().enumerate() {
            let key = format!("{}{}", keys[k], s + 1);
            close(value(&cells, "table2-run", "initial", &key), sub["initial"][f].as_f64().unwrap(), &format!("initial {key}"));
            for solve in sub["solves"].as_array().unwrap() {
                let label = solve["label"].as_str().unwrap();
                close(value(&cells, "table2-run", label, &key), solve["outcome"]["metrics"][f].as_f64().unwrap(), &format!("{label} {key}"));
                checked += 1;
            }
        }
        close(value(&cells, "diagnostics-table", "TLS+PF", &format!("condT{}", s + 1)), sub["solves"][2]["outcome"]["diagnostics"]["conditionT"].as_f64().unwrap(), "cond(T)");
    }
    assert!(checked >= 30, "only {checked} solve cells");
    // The printed text of a cell is its value to four significant digits.
    let c = cells.iter().find(|c| c.table == "table2-run" && c.tag.attr("data-col") == Some("TLS+PF") && c.tag.attr("data-metric") == Some("dG1")).unwrap();
    let v: f64 = c.tag.attr("data-value").unwrap().parse().unwrap();
    let shown: f64 = c.text.parse().unwrap();
    assert!((shown - v).abs() <= 0.005 * v.abs(), "{} shown for {v}", c.text);
    // Figs. 2–5 inline, as SVG elements.
    let svgs = tokens(&html).into_iter().filter(|t| matches!(t, Token::Start(tag) if tag.name == "svg")).count();
    assert_eq!(svgs, 4);
}

/// Every reference to another resource a browser would fetch: an element that loads one, an
/// attribute naming one (any `href` but the setting's link to its page), or a `url(` or
/// `@import` in the style sheet.
fn external_references(html: &str) -> Vec<String> {
    let mut found = Vec::new();
    let style = html.split("<style>").nth(1).and_then(|s| s.split("</style>").next()).unwrap_or("");
    for p in ["url(", "@import"] {
        if style.to_ascii_lowercase().contains(p) {
            found.push(format!("style: {p}"));
        }
    }
    for t in tokens(html) {
        if let Token::Start(tag) = t {
            if ["link", "script", "iframe", "object", "embed", "img", "image", "video", "audio", "source", "use", "base"].contains(&tag.name.as_str()) {
                found.push(format!("<{}>", tag.name));
            }
            for (k, v) in &tag.attrs {
                let linked = k == "href" && tag.name == "a" && tag.attr("id") == Some("setting-link");
                if ["src", "srcset", "data", "poster", "xlink:href", "href", "background"].contains(&k.as_str()) && !linked || v.to_ascii_lowercase().contains("url(") {
                    found.push(format!("{}: {k}={v}", tag.name));
                }
            }
        }
    }
    found
}

#[test]
fn the_report_loads_nothing_and_links_only_to_its_page() {
    let html = default_report();
    assert!(external_references(&html).is_empty(), "{:?}", external_references(&html));
    assert!(!html.contains("http://") && !html.contains("https://"), "an address in the default report");
    let csp = tokens(&html).into_iter().find_map(|t| match t {
        Token::Start(tag) if tag.attr("http-equiv") == Some("Content-Security-Policy") => tag.attr("content").map(str::to_string),
        _ => None,
    });
    assert!(csp.as_deref().is_some_and(|c| c.starts_with("default-src 'none'")), "{csp:?}");
    // A page address: the one link, with the setting's own hash.
    let mut r = ReportRequest::new(Config::default());
    r.link = Some("https://example.org/ddpp/?lecture=1&room=2#seed=99".into());
    let html = build(&r).unwrap();
    assert!(external_references(&html).is_empty(), "{:?}", external_references(&html));
    let link = tokens(&html).into_iter().find_map(|t| match t {
        Token::Start(tag) if tag.attr("id") == Some("setting-link") => tag.attr("href").map(str::to_string),
        _ => None,
    });
    // The address kept (its & escaped in the file, read back here), the hash replaced by the
    // setting's: the defaults are column (d).
    assert_eq!(link.as_deref(), Some("https://example.org/ddpp/?lecture=1&room=2#preset=d"));
    assert!(html.contains("?lecture=1&amp;room=2"));
}

#[test]
fn user_text_is_escaped_or_refused() {
    // A link carrying markup is refused, naming the field.
    for link in ["https://example.org/<script>alert(1)</script>#x", "javascript:alert(1)#x", "https://example.org/\"><script>#x"] {
        let mut r = ReportRequest::new(Config::default());
        r.link = Some(link.into());
        let e = build(&r).unwrap_err();
        assert!(e.to_string().starts_with("link "), "{link}: {e}");
    }
    // Unknown fields of the page's request and of its configuration are refused by name.
    let e = ReportRequest::from_value(serde_json::json!({"config": {}, "<script>": 1})).unwrap_err();
    assert!(e.to_string().contains("unknown field"), "{e}");
    let e = ReportRequest::from_value(serde_json::json!({"config": {"<script>alert(1)</script>": 1}})).unwrap_err();
    assert!(e.to_string().contains("<script>"), "the error names the field: {e}");
    let e = ReportRequest::from_value(serde_json::json!({"config": {}, "preset": "<script>"})).and_then(|r| build(&r)).unwrap_err();
    assert!(e.to_string().starts_with("preset "), "{e}");
    // Text that reaches the file (a Monte Carlo summary's labels and notes come from the page)
    // appears escaped.
    let config = Config::default();
    let mut mc = ddpp::studies::montecarlo(&config, 3, ddpp::studies::Vary::Noise, Some(1)).unwrap();
    mc.solves[0].label = "<script>alert('x')</script>".into();
    mc.stability_notes.push("<img src=x onerror=alert(1)>".into());
    let request = serde_json::json!({"config": config, "montecarlo": {"config": config, "summary": mc}});
    let html = build(&ReportRequest::from_value(request).unwrap()).unwrap();
    assert!(!html.to_ascii_lowercase().contains("<script") && !html.contains("<img"), "markup reached the file");
    assert!(html.contains("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;"));
    assert!(external_references(&html).is_empty(), "{:?}", external_references(&html));
}

#[test]
fn a_monte_carlo_of_another_setting_is_refused() {
    let config = Config::default();
    let mc = ddpp::studies::montecarlo(&config, 2, ddpp::studies::Vary::Noise, Some(1)).unwrap();
    let mut other = config.clone();
    other.solver.prefilter.order = 7;
    let e = ReportRequest::from_value(serde_json::json!({"config": other, "montecarlo": {"config": config, "summary": mc}})).unwrap_err();
    assert!(e.to_string().starts_with("montecarlo.config "), "{e}");
    let mut bad = mc.clone();
    bad.solves[0].subsystems.pop();
    let e = build(&ReportRequest { montecarlo: Some(bad), ..ReportRequest::new(config) }).unwrap_err();
    assert!(e.to_string().starts_with("montecarlo.summary.solves[0].subsystems "), "{e}");
}

#[test]
fn the_monte_carlo_and_validation_sections_hold_their_studies_numbers() {
    let config = Config::default();
    let mc = ddpp::studies::montecarlo(&config, 6, ddpp::studies::Vary::Noise, Some(1)).unwrap();
    let settings = ddpp::studies::ValidationSettings::default();
    let run = ddpp::run(&config).unwrap();
    let v = ddpp::studies::validate_gains(&config, &run, &settings).unwrap();
    let html = build(&ReportRequest { montecarlo: Some(mc.clone()), validation: Some(settings), ..ReportRequest::new(config) }).unwrap();
    assert_eq!(sections(&html), ["setting", "table2", "figures", "diagnostics", "montecarlo", "validation"]);
    let cells = cells(&html);
    for solve in &mc.solves {
        for s in 0..2 {
            for (k, q) in solve.subsystems[s].metrics.iter().enumerate() {
                let metric = ddpp::studies::METRICS[s * 5 + k];
                let q = q.as_ref().unwrap();
                close(value(&cells, &format!("montecarlo-sub{}", s + 1), &solve.label, metric), q.median, &format!("{} {metric}", solve.label));
            }
        }
    }
    let verdicts: Vec<(String, String)> = cells.iter().filter(|c| c.table == "validation-table" && c.tag.attr("data-metric") == Some("verdict")).map(|c| (c.tag.attr("data-col").unwrap().to_string(), c.text.clone())).collect();
    assert_eq!(verdicts.len(), v.runs.len());
    for (run, (label, text)) in v.runs.iter().zip(&verdicts) {
        assert_eq!(&run.label, label);
        assert_eq!(text, if run.verdict.stays_up { "stays up" } else { "falls" }, "{label}");
        match run.verdict.late_peak_deg {
            Some(p) => close(value(&cells, "validation-table", label, "latePeak"), p, "late peak"),
            None => assert!(cells.iter().any(|c| c.table == "validation-table" && c.tag.attr("data-col") == Some(label.as_str()) && c.tag.attr("data-metric") == Some("latePeak") && c.text == "–"), "{label}"),
        }
        let model = cells.iter().find(|c| c.table == "validation-table" && c.tag.attr("data-col") == Some(label.as_str()) && c.tag.attr("data-metric") == Some("model")).map(|c| c.text.as_str());
        assert_eq!(model, Some(ddpp::studies::model_reading(&run.verdict)), "{label}");
    }
    let svgs = tokens(&html).into_iter().filter(|t| matches!(t, Token::Start(tag) if tag.name == "svg")).count();
    assert_eq!(svgs, 6, "Figs. 2–5, the Monte Carlo and the validation");
}
