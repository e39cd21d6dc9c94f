//! The documentation says what the code does: docs/model.md's table of
//! parameters is the registry's (`src/hysteresis/param.rs` and each law's
//! `PARAMS`), row for row. When a parameter, a unit, a range or a default
//! bound changes, this test fails until the table is regenerated: run it
//! with `-- --nocapture` and paste the table it prints.

use hysfit::hysteresis::param::Free;
use hysfit::hysteresis::{ModelKind, Param};

fn registry_table() -> String {
    let mut out = String::from(
        "| key | symbol | SI unit | shown as | physical range | identification bounds | laws (default when optional) |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for p in Param::SCALARS.into_iter().chain([Param::Psi(1)]) {
        let i = p.info();
        let laws: Vec<String> = ModelKind::EVERY
            .iter()
            .filter_map(|m| {
                let l = m.param(p).map(|l| (l.default, l.free));
                let reported = m.reported_shape().contains(&p);
                match l {
                    Some((Some(d), _)) => Some(format!("{m} ({d})")),
                    Some((None, Free::Damage(rule))) => Some(format!("{m} (damage: {rule})")),
                    Some((None, _)) => Some(m.to_string()),
                    None if reported => Some(format!("{m} (reported)")),
                    None => None,
                }
            })
            .collect();
        let key = if p == Param::Psi(1) { "`psi_1` … `psi_6`".to_string() } else { format!("`{}`", i.name) };
        let symbol = if p == Param::Psi(1) { "ψ₁ … ψ₆" } else { i.symbol };
        let shown = if i.display_unit.is_empty() { "–" } else { i.display_unit };
        // a | inside a cell is escaped, or Markdown reads a new column
        let cell = |s: String| s.replace('|', "\\|");
        out.push_str(&format!(
            "| {key} | {symbol} | {} | {shown} | {} | {} | {} |\n",
            i.unit,
            i.range.interval(),
            // ψᵢ are reported, never searched by name
            if matches!(p, Param::Psi(_)) { "–".to_string() } else { cell(i.search.to_string()) },
            cell(laws.join(", "))
        ));
    }
    out
}

#[test]
fn the_parameter_table_of_docs_model_is_the_registry() {
    let table = registry_table();
    println!("{table}");
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/model.md")).unwrap();
    assert!(doc.contains(&table), "docs/model.md §1 does not hold the registry's table; it should read:\n{table}");
}
