#!/usr/bin/env python3
"""Loads a canopy report in real headless Chromium and fails on any console error, page error,
failed request, request leaving the machine, or image that did not load.

usage: check_report_browser.py REPORT_DIR [--expect-failure]

Chromium is Debian's (/usr/bin/chromium, started with --headless --no-sandbox --disable-gpu
--disable-background-networking), driven by Playwright from PyPI (no browser download).
--expect-failure inverts the verdict: CI runs it on a deliberately broken copy of the page to
show that the check can fail.
"""

import json
import pathlib
import sys

from playwright.sync_api import sync_playwright

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]


def check(report_dir: pathlib.Path) -> list[str]:
    page_file = report_dir / "index.html"
    expected = len(json.loads((report_dir / "report.json").read_text())["figures"])
    problems: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
        page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
        page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url[:120]} ({r.failure})"))
        page.on("request", lambda r: problems.append(f"network request: {r.url[:120]}")
                if not r.url.startswith(("file:", "data:")) else None)
        page.goto(page_file.resolve().as_uri(), wait_until="load")
        images = page.evaluate(
            "() => Array.from(document.images).map(i => ({alt: i.alt, ok: i.complete && i.naturalWidth > 0, w: i.naturalWidth}))")
        broken = [i["alt"] for i in images if not i["ok"]]
        if broken:
            problems.append(f"{len(broken)} images did not load, first: {broken[0][:100]}")
        if len(images) != expected:
            problems.append(f"{len(images)} images in the page, report.json lists {expected} figures")
        headings = page.evaluate("() => Array.from(document.querySelectorAll('h2')).map(h => h.textContent)")
        for h in ["Requirements", "Failed runs", "Recontact", "Loads", "Deployment", "Touchdown", "Sensitivity", "Convergence"]:
            if h not in headings:
                problems.append(f"section missing: {h}")
        page.screenshot(path=str(report_dir.parent / f"{report_dir.name}-screenshot.png"))
        browser.close()
    print(f"browser: {page_file}: {len(images)} images, {len(images) - len(broken)} loaded, "
          f"{len(problems)} problems")
    return problems


def main() -> int:
    report_dir = pathlib.Path(sys.argv[1])
    expect_failure = "--expect-failure" in sys.argv[2:]
    problems = check(report_dir)
    for p in problems[:20]:
        print("  " + p)
    if expect_failure:
        if problems:
            print("browser: the broken page was caught, as it must be")
            return 0
        print("browser: FAILED to notice a broken page")
        return 1
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
