//! The batch report: one self-contained HTML page (styles, the sorting
//! script and the pictures inline as `data:` URIs; nothing fetched to view
//! it): the summary table (sortable by any column), per object × hand the
//! best grasps' pictures and numbers, and the failed and missing items.

use super::{Coverage, Record, SummaryRow};
use base64::Engine;

/// One picture of a grasp for the report.
pub struct Picture {
    /// Object label.
    pub object: String,
    /// Hand label.
    pub hand: String,
    /// Caption (rank, ε, seed, success).
    pub caption: String,
    /// PNG bytes.
    pub png: Vec<u8>,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}"))
        .unwrap_or_else(|| "–".into())
}

/// The best `n` grasps per object × hand over all seeds: `(object, hand,
/// seed, grasp)` by decreasing ε.
pub fn best_grasps(records: &[Record], n: usize) -> Vec<(String, String, u64, super::RecordGrasp)> {
    type Group = ((String, String), Vec<(u64, super::RecordGrasp)>);
    let mut groups: Vec<Group> = Vec::new();
    for r in records {
        let Some(p) = &r.plan else { continue };
        let key = (r.object.clone(), r.hand.clone());
        let k = match groups.iter().position(|g| g.0 == key) {
            Some(k) => k,
            None => {
                groups.push((key, Vec::new()));
                groups.len() - 1
            }
        };
        groups[k]
            .1
            .extend(p.grasps.iter().map(|g| (r.seed, g.clone())));
    }
    let mut out = Vec::new();
    for ((o, h), mut gs) in groups {
        let eps = |g: &super::RecordGrasp| g.grasp.epsilon.unwrap_or(0.0);
        gs.sort_by(|a, b| eps(&b.1).total_cmp(&eps(&a.1)).then(a.0.cmp(&b.0)));
        for (seed, g) in gs.into_iter().take(n) {
            out.push((o.clone(), h.clone(), seed, g));
        }
    }
    out
}

/// The plots section: ε and the robustness score of every validated grasp
/// against its success (inline SVG, with each score's ROC AUC); empty when
/// no grasp was validated.
pub fn plots(records: &[Record]) -> String {
    use crate::render::plots::scatter_svg;
    let grasps: Vec<&super::RecordGrasp> = records
        .iter()
        .filter_map(|r| r.plan.as_ref())
        .flat_map(|p| p.grasps.iter())
        .filter(|g| g.success.is_some())
        .collect();
    if grasps.is_empty() {
        return String::new();
    }
    let mut s = String::from("<h2>Validation plots</h2>\n<div id=\"plots\">\n");
    // Held per push direction, over every item's validated grasps.
    let (mut held, mut n) = ([0usize; 6], 0usize);
    for v in records.iter().filter_map(|r| r.validation.as_ref()) {
        n += v.validated;
        for k in 0..6 {
            held[k] += v.held_per_direction[k];
        }
    }
    if n > 0 {
        let labels = ["+x", "-x", "+y", "-y", "+z", "-z"];
        let bars: Vec<(String, f64, usize)> = (0..6)
            .map(|k| (labels[k].to_string(), held[k] as f64 / n as f64, n))
            .collect();
        match crate::render::plots::bars_svg(
            &bars,
            "grasps held per push direction (all items)",
            "held",
            (640, 380),
        ) {
            Ok(svg) => s += &format!("<figure class=\"plot\">{svg}</figure>\n"),
            Err(e) => s += &format!("<p class=\"bad\">{}</p>\n", esc(&e.to_string())),
        }
    }
    for (name, title, pts) in [
        (
            "ε (largest-ball quality)",
            "ε vs validated success",
            grasps
                .iter()
                .filter_map(|g| Some((g.grasp.epsilon?, g.success?)))
                .collect::<Vec<_>>(),
        ),
        (
            "robustness (1 − worst push motion / its limit)",
            "robustness vs validated success",
            grasps
                .iter()
                .filter_map(|g| Some((g.grasp.robustness?, g.success?)))
                .collect(),
        ),
    ] {
        if pts.is_empty() {
            continue;
        }
        match scatter_svg(&pts, name, title, crate::validate::auc(&pts), (640, 380)) {
            Ok(svg) => s += &format!("<figure class=\"plot\">{svg}</figure>\n"),
            Err(e) => s += &format!("<p class=\"bad\">{}</p>\n", esc(&e.to_string())),
        }
    }
    s += "</div>\n";
    s
}

/// The page.
pub fn html(
    title: &str,
    rows: &[SummaryRow],
    records: &[Record],
    coverage: &Coverage,
    pictures: &[Picture],
) -> String {
    let mut s = String::new();
    s += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n";
    s += &format!("<title>grasplab batch: {}</title>\n", esc(title));
    s += "<style>body{font-family:sans-serif;margin:2em;color:#222}table{border-collapse:collapse}\
th,td{border:1px solid #bbb;padding:4px 8px;text-align:right}th{background:#eef;cursor:pointer}\
td:first-child,td:nth-child(2){text-align:left}figure{display:inline-block;margin:6px}\
figcaption{font-size:small}.bad{color:#a00}</style>\n</head><body>\n";
    s += &format!("<h1>grasplab batch: {}</h1>\n", esc(title));
    s += &format!(
        "<p id=\"coverage\">{} of {} items done, {} failed, {} missing, {} stale.</p>\n",
        coverage.done,
        coverage.expected,
        coverage.failed.len(),
        coverage.missing.len(),
        coverage.stale.len()
    );
    s += "<h2>Summary</h2>\n<p>Click a column header to sort.</p>\n<table id=\"summary\"><thead><tr>";
    for h in [
        "object",
        "hand",
        "items",
        "failed",
        "grasps found",
        "best ε",
        "success rate",
        "plan time (s)",
        "validation time (s)",
        "scenes passed",
    ] {
        s += &format!("<th>{h}</th>");
    }
    s += "</tr></thead><tbody>\n";
    for r in rows {
        s += &format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.2}</td><td>{:.2}</td><td>{}</td></tr>\n",
            esc(&r.object),
            esc(&r.hand),
            r.items,
            r.failed,
            r.grasps_found,
            num(r.best_epsilon, 4),
            r.success_rate.map(|x| format!("{:.0} %", 100.0 * x)).unwrap_or_else(|| "–".into()),
            r.plan_time_s,
            r.validate_time_s,
            r.scene_pass_rate.map(|x| format!("{:.0} %", 100.0 * x)).unwrap_or_else(|| "–".into())
        );
    }
    s += "</tbody></table>\n";
    s += &plots(records);
    s += "<h2>Best grasps</h2>\n";
    let mut last: Option<(&str, &str)> = None;
    for p in pictures {
        if last != Some((&p.object, &p.hand)) {
            s += &format!("<h3>{} × {}</h3>\n", esc(&p.object), esc(&p.hand));
            last = Some((&p.object, &p.hand));
        }
        s += &format!(
            "<figure><img alt=\"{}\" src=\"data:image/png;base64,{}\"><figcaption>{}</figcaption></figure>\n",
            esc(&p.caption),
            base64::engine::general_purpose::STANDARD.encode(&p.png),
            esc(&p.caption)
        );
    }
    if pictures.is_empty() {
        s += "<p>No grasps to show.</p>\n";
    }
    let scenes: Vec<&Record> = records.iter().filter(|r| r.scene.is_some()).collect();
    if !scenes.is_empty() {
        s += "<h2>Task scenes</h2>\n<ul id=\"scenes\">\n";
        for r in scenes {
            let sc = r.scene.as_ref().expect("filtered");
            let failed: Vec<String> = sc
                .checks
                .iter()
                .filter(|c| !c.passed)
                .map(|c| format!("{} = {}", c.name, c.value))
                .collect();
            s += &format!(
                "<li{}>{} × {} (seed {}): {}{}</li>\n",
                if sc.passed { "" } else { " class=\"bad\"" },
                esc(&r.object),
                esc(&r.hand),
                r.seed,
                if sc.passed {
                    "passed".to_string()
                } else {
                    format!("failed: {}", esc(&failed.join(", ")))
                },
                sc.stopped
                    .as_ref()
                    .map(|w| format!(" (stopped: {})", esc(w)))
                    .unwrap_or_default()
            );
        }
        s += "</ul>\n";
    }
    s += "<h2>Failures</h2>\n<ul id=\"failures\">\n";
    let mut any = false;
    for r in records.iter().filter(|r| r.status != super::Status::Ok) {
        any = true;
        s += &format!(
            "<li class=\"bad\">{} ({} × {}, seed {}): {}</li>\n",
            esc(&r.id),
            esc(&r.object),
            esc(&r.hand),
            r.seed,
            esc(r.error.as_deref().unwrap_or("failed"))
        );
    }
    for id in &coverage.missing {
        any = true;
        s += &format!("<li class=\"bad\">{} missing (not run yet)</li>\n", esc(id));
    }
    if !any {
        s += "<li>none</li>\n";
    }
    s += "</ul>\n";
    // Sorting: numbers numerically ("–" last), text alphabetically; a second
    // click reverses.
    s += r#"<script>
document.querySelectorAll('#summary th').forEach(function (th, col) {
  th.addEventListener('click', function () {
    var body = document.querySelector('#summary tbody');
    var rows = Array.prototype.slice.call(body.rows);
    var dir = th.dataset.dir === 'asc' ? -1 : 1;
    th.dataset.dir = dir === 1 ? 'asc' : 'desc';
    var key = function (r) { var t = r.cells[col].textContent; var v = parseFloat(t); return isNaN(v) ? t : v; };
    rows.sort(function (a, b) {
      var x = key(a), y = key(b);
      if (typeof x === 'number' && typeof y === 'number') return dir * (x - y);
      if (typeof x === 'number') return -1;
      if (typeof y === 'number') return 1;
      return dir * String(x).localeCompare(String(y));
    });
    rows.forEach(function (r) { body.appendChild(r); });
  });
});
// For checks (headless browsers): how many pictures decoded.
window.addEventListener('load', function () {
  var ok = Array.prototype.filter.call(document.images, function (i) {
    return i.complete && i.naturalWidth > 0;
  }).length;
  document.body.setAttribute('data-images-ok', String(ok));
});
</script>
</body></html>
"#;
    s
}
