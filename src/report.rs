//! A report as a list of blocks, rendered to Markdown (images linked) or to
//! a single HTML page (images embedded as base64 data URIs, so the file
//! stands alone). No IO: the caller supplies the image bytes.

use base64::Engine as _;

/// One block of a report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A heading of level 1–3.
    Heading(u8, String),
    /// A paragraph (plain text; `**bold**` is kept in Markdown and rendered in HTML).
    Paragraph(String),
    /// A bullet list.
    List(Vec<String>),
    /// A figure: the PNG file (relative to the report) and its caption.
    Figure {
        /// PNG path relative to the report.
        png: String,
        /// SVG path relative to the report.
        svg: String,
        /// Caption.
        caption: String,
    },
    /// A table: header and rows of cells.
    Table {
        /// Column names.
        header: Vec<String>,
        /// Rows.
        rows: Vec<Vec<String>>,
    },
}

/// The report as Markdown.
pub fn markdown(blocks: &[Block]) -> String {
    let mut s = String::new();
    for b in blocks {
        match b {
            Block::Heading(l, t) => {
                s.push_str(&"#".repeat((*l).clamp(1, 6) as usize));
                s.push(' ');
                s.push_str(t);
                s.push_str("\n\n");
            }
            Block::Paragraph(t) => {
                s.push_str(t);
                s.push_str("\n\n");
            }
            Block::List(items) => {
                for i in items {
                    s.push_str("* ");
                    s.push_str(i);
                    s.push('\n');
                }
                s.push('\n');
            }
            Block::Figure { png, svg, caption } => {
                s.push_str(&format!("![{caption}]({png})\n\n*{caption}* ([SVG]({svg}))\n\n"));
            }
            Block::Table { header, rows } => {
                s.push_str(&format!("| {} |\n", header.join(" | ")));
                s.push_str(&format!("|{}\n", "---|".repeat(header.len())));
                for r in rows {
                    s.push_str(&format!("| {} |\n", r.join(" | ")));
                }
                s.push('\n');
            }
        }
    }
    s
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// `**x**` → `<strong>x</strong>` on escaped text.
fn inline(t: &str) -> String {
    let e = escape(t);
    let mut out = String::new();
    for (i, part) in e.split("**").enumerate() {
        if i % 2 == 1 {
            out.push_str("<strong>");
            out.push_str(part);
            out.push_str("</strong>");
        } else {
            out.push_str(part);
        }
    }
    out
}

/// The report as one HTML page; `image(png)` gives the bytes of each figure
/// (a figure without bytes is linked instead).
pub fn html<'a>(title: &str, blocks: &[Block], image: &dyn Fn(&str) -> Option<&'a [u8]>) -> String {
    let mut s = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>\n\
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; line-height: 1.45; }}\n\
table {{ border-collapse: collapse; margin: 1em 0; }}\n\
td, th {{ border: 1px solid #bbb; padding: 3px 8px; text-align: right; }}\n\
th {{ background: #eee; }}\n\
figure {{ margin: 1.5em 0; }} img {{ max-width: 100%; }}\n\
figcaption {{ font-style: italic; }}\n</style>\n</head>\n<body>\n",
        escape(title)
    );
    for b in blocks {
        match b {
            Block::Heading(l, t) => {
                let l = (*l).clamp(1, 6);
                s.push_str(&format!("<h{l}>{}</h{l}>\n", inline(t)));
            }
            Block::Paragraph(t) => s.push_str(&format!("<p>{}</p>\n", inline(t))),
            Block::List(items) => {
                s.push_str("<ul>\n");
                for i in items {
                    s.push_str(&format!("<li>{}</li>\n", inline(i)));
                }
                s.push_str("</ul>\n");
            }
            Block::Figure { png, svg, caption } => {
                let src = match image(png) {
                    Some(bytes) => format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes)),
                    None => escape(png),
                };
                s.push_str(&format!(
                    "<figure><img src=\"{src}\" alt=\"{}\"><figcaption>{} (<a href=\"{}\">SVG</a>)</figcaption></figure>\n",
                    escape(caption),
                    inline(caption),
                    escape(svg)
                ));
            }
            Block::Table { header, rows } => {
                s.push_str("<table>\n<tr>");
                for h in header {
                    s.push_str(&format!("<th>{}</th>", inline(h)));
                }
                s.push_str("</tr>\n");
                for r in rows {
                    s.push_str("<tr>");
                    for c in r {
                        s.push_str(&format!("<td>{}</td>", inline(c)));
                    }
                    s.push_str("</tr>\n");
                }
                s.push_str("</table>\n");
            }
        }
    }
    s.push_str("</body>\n</html>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_markdown_and_standalone_html() {
        let blocks = vec![
            Block::Heading(1, "Study".into()),
            Block::Paragraph("**reproduced**: a < b".into()),
            Block::Figure { png: "f.png".into(), svg: "f.svg".into(), caption: "Fig. 5".into() },
            Block::Table { header: vec!["law".into(), "σ".into()], rows: vec![vec!["bw".into(), "1.0".into()]] },
        ];
        let md = markdown(&blocks);
        assert!(md.starts_with("# Study\n") && md.contains("![Fig. 5](f.png)") && md.contains("| bw | 1.0 |"));
        let page = html("t", &blocks, &|_| Some(&[1u8, 2, 3][..]));
        assert!(page.contains("<strong>reproduced</strong>: a &lt; b"));
        assert!(page.contains("data:image/png;base64,AQID"));
        assert!(page.contains("<td>bw</td>"));
    }
}
