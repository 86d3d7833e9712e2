"""The report as one self-contained HTML page, from the same Markdown as ``report.md``.

``html_page(markdown_text, base_dir)`` renders the Markdown (CommonMark with
tables, markdown-it-py), embeds every image as a ``data:`` URI (so the page can
be mailed or opened anywhere), and adds a small script that, once the page has
loaded, counts the images that decoded and the tables without rows and writes
the counts to ``<body data-images-total data-images-ok data-tables data-tables-empty>``
(what the browser test reads). ``caption(stem)`` is the one-line caption of each
figure, shown under it in both the Markdown and the HTML report.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

from markdown_it import MarkdownIt

#: captions by figure-name prefix (the paper's figure numbers; ours from 21 on)
CAPTIONS = {
    "fig00": "The wheel's meridional section with its named faces (gmsh physical groups).",
    "fig01": "UIC60 rail section: the FE section, head/web/foot regions, centroid and shear "
             "centre.",
    "fig07": "Wheel receptance at the contact with shunts on every circuit (reduced modal "
             "model); `make verify` draws it with the full-FE check beside it.",
    "fig08": "The half-power construction of eq 17 on a shunted response.",
    "fig09": "Axial mode shapes (m, 0) of the free wheelset.",
    "fig10": "Wheel point mobility at the contact, lateral and vertical (modal sum, eq 1 "
             "damping).",
    "fig11": "Track point mobility at the railhead: vertical, lateral with head roll, lateral "
             "bending only; the state-space fits.",
    "fig12": "The piezoelectric patches on the wheel and the nodal lines of (2,0) and (3,0).",
    "fig13": "Velocities of wheel and rail at the contact during the squeal transient, no shunts.",
    "fig14a": "Spectrum of the wheel's lateral velocity over the limit cycle, no shunts.",
    "fig14b": "Third-octave SPL at the 1 m point, no shunts (unweighted).",
    "fig15": "SPL maps in the near and far planes at two instants, no shunts.",
    "fig16": "RL shunts tuned to (2,0) or to (3,0): SPL at 1 m and wheel velocity.",
    "fig17": "RL shunts tuned to one mode: spectra of the wheel's lateral velocity.",
    "fig18": "R shunt and multimode RL shunts: SPL at 1 m and wheel velocity.",
    "fig19": "R shunt and multimode RL shunts: spectra of the wheel's lateral velocity.",
    "fig20": "SPL reduction maps (no shunt minus multimode RL) in the near and far planes.",
    "fig21": "Beyond the paper: the circuits as states against the paper's added damping.",
    "fig22": "Beyond the paper: squeal (linear stability) over creepage and speed, per scenario; "
             "wheel-led and rail-led points marked.",
    "fig23": "Beyond the paper: robustness of the shunts to a detuned inductance.",
    "fig24": "Beyond the paper: the squeal regimes over the friction slope, per rail model and "
             "shunt state.",
    "fig_conv": "Convergence study.",
}


def caption(stem: str) -> str:
    """One-line caption of a figure file stem (``fig13_velocity_time_as_printed``)."""
    key = next((k for k in sorted(CAPTIONS, key=len, reverse=True) if stem.startswith(k)), None)
    text = CAPTIONS.get(key, "")
    if stem.endswith("_as_printed"):
        text += " Inputs as printed (eq 7-9, head-roll rail)."
    elif key is not None and key[3:5].isdigit() and 13 <= int(key[3:5]) <= 23:
        text += " The paper case."
    return text.strip()


_CHECK = """<script>
window.addEventListener("load", function () {
  var imgs = Array.from(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  var tabs = Array.from(document.querySelectorAll("table"));
  var empty = tabs.filter(function (t) { return t.querySelectorAll("tbody tr").length === 0; });
  document.body.dataset.imagesTotal = imgs.length;
  document.body.dataset.imagesOk = ok;
  document.body.dataset.tables = tabs.length;
  document.body.dataset.tablesEmpty = empty.length;
});
</script>"""

_STYLE = """<style>
body { font-family: system-ui, sans-serif; max-width: 1400px; margin: 2em auto; padding: 0 1em;
       line-height: 1.45; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.86em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; vertical-align: top; }
th { background: #f3f3f3; }
img { max-width: 100%; border: 1px solid #eee; }
p.caption { font-size: 0.9em; color: #444; margin-top: 0.2em; }
code { background: #f5f5f5; padding: 0 0.2em; }
td code { font-size: 0.8em; word-break: break-all; }
</style>"""


def _embed(match: re.Match, base: Path) -> str:
    src = html.unescape(match.group(1))
    path = (base / src).resolve()
    if not path.exists():
        return match.group(0)  # left as is: the browser test reports it as not loaded
    data = base64.b64encode(path.read_bytes()).decode()
    return f'src="data:image/png;base64,{data}"'


def html_page(markdown_text: str, base_dir: str | Path, title: str = "wheelsqueal report") -> str:
    """Return the self-contained HTML page of the report's Markdown (module card)."""
    body = MarkdownIt("commonmark").enable("table").render(markdown_text)
    body = re.sub(r'src="([^"]+\.png)"', lambda m: _embed(m, Path(base_dir)), body)
    return (f"<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n{_STYLE}\n</head>\n<body>\n{body}\n"
            f"{_CHECK}\n</body>\n</html>\n")
