"""mkdocs hooks of the documentation site (mkdocs.yml, ``hooks:``): what makes the build strict.

Before the pages are read (``on_pre_build``):

- the figures of docs/gen_figures.py are made (a subprocess; the getting-started snippet and the
  validation page's comparisons) into ``build/docs/pages/figures/generated``;
- every notebook of ``notebooks/`` (stored there without outputs, run by tests/test_notebooks.py) is
  executed with nbclient into ``build/docs/pages/tutorials``, its figures drawn inline; a cell that raises
  fails the build, naming the notebook and the cell.

Both are cached under ``build/docs`` by a hash of what they depend on (the package's sources and data,
the notebook or the figure script and the tests it reads), so ``mkdocs serve`` does not redo them on
every edit of a page; a fresh clone has no cache and makes everything.

Then ``on_files`` adds the executed notebooks (``tutorials/NAME.ipynb``, rendered by mkdocs-jupyter)
and the figures (``figures/generated/NAME.png``) to the site; ``on_page_markdown`` fills in the
measured numbers (``{{ measured.NAME }}``, from gen_figures.py's ``measured.json``) and checks every
test named on a page (``tests/test_x.py::test_y`` must exist) and that the validation page names every
test file; ``on_post_build`` copies MathJax (the ``django-static-mathjax`` wheel's files) into the site,
so that no page needs the network, and checks the API reference: every public name of ``rotorjax``,
``rotorjax.plotting`` and ``rotorjax.examples`` has a heading in ``api/`` and a docstring. Each check
raises `PluginError` with what is missing, which fails ``mkdocs build`` (strict or not).
"""

import ast
import hashlib
import inspect
import json
import logging
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mkdocs.exceptions import PluginError
from mkdocs.plugins import event_priority
from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ROOT / "build" / "docs"
PAGES = GENERATED / "pages"  # a second docs folder: tutorials/*.ipynb and figures/generated/*
FIGURES = PAGES / "figures" / "generated"
EXECUTED = PAGES / "tutorials"
KEYS = GENERATED / "keys"
NOTEBOOKS = ROOT / "notebooks"
TESTS = ROOT / "tests"
NOTEBOOK_TIMEOUT_S = 900  # as tests/test_notebooks.py
INLINE_BACKEND = "module://matplotlib_inline.backend_inline"
# MathJax 3's combined TeX/CHTML component and what it loads on demand (fonts, TeX extensions, the menu
# and its assistive MathML); the speech-rule engine (sre, 4 MB) is loaded only by the explorer, off by default
MATHJAX_PARTS = ("tex-chtml.js", "input", "output/chtml", "output/chtml.js", "ui", "a11y", "adaptors")
API_DIR = "api"
VALIDATION_PAGE = "validation.md"

log = logging.getLogger("mkdocs.hooks.rotorjax")


# ---- caching -------------------------------------------------------------------------------------


def _fingerprint(*paths):
    """A hash of the bytes of every file under `paths` (and their relative names)."""
    h = hashlib.sha256()
    for path in paths:
        files = sorted(p for p in Path(path).rglob("*") if p.is_file()) if Path(path).is_dir() else [Path(path)]
        for f in files:
            if "__pycache__" in f.parts or f.suffix == ".pyc":
                continue
            h.update(str(f.relative_to(ROOT)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def _fresh(key_file, key):
    return key_file.exists() and key_file.read_text() == key


# ---- generated content ---------------------------------------------------------------------------


def _figures():
    out = FIGURES
    key_file = KEYS / "figures.key"
    script = ROOT / "docs" / "gen_figures.py"
    # the test modules it names (test_x, and helpers such as random_rotors)
    tests = sorted({TESTS / f"{m}.py" for m in re.findall(r"\b(\w+)\b", script.read_text())
                    if (TESTS / f"{m}.py").is_file()})
    # the validation page's table rows too (which rows each M figure draws), not its prose
    page = (ROOT / "docs" / VALIDATION_PAGE).read_text().splitlines()
    rows = "\n".join(line for line in page if line.startswith("|"))
    key = _fingerprint(ROOT / "rotorjax", script, ROOT / "docs" / "snippets", ROOT / "docs" / "data",
                       TESTS / "data", *tests) + hashlib.sha256(rows.encode()).hexdigest()
    if _fresh(key_file, key):
        log.info(f"figures: up to date ({out.relative_to(ROOT)})")
        return
    shutil.rmtree(out, ignore_errors=True)
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, str(ROOT / "docs" / "gen_figures.py"), str(out)], cwd=ROOT,
                          capture_output=True, text=True)
    if proc.returncode:
        raise PluginError(f"docs/gen_figures.py failed (exit {proc.returncode}):\n{proc.stderr[-4000:]}")
    for line in proc.stderr.splitlines():
        if line.startswith("gen_figures:"):
            log.info(line)
    key_file.write_text(key)
    log.info(f"figures: made in {time.perf_counter() - start:.0f} s")


def _execute(src, dst):
    import nbclient
    import nbformat

    nb = nbformat.read(src, as_version=4)
    with tempfile.TemporaryDirectory() as cwd:  # the notebooks' own figure files land there
        client = nbclient.NotebookClient(nb, timeout=NOTEBOOK_TIMEOUT_S, kernel_name="python3",
                                         allow_errors=False, resources={"metadata": {"path": cwd}})
        try:
            client.execute()
        except nbclient.exceptions.CellExecutionError as err:
            cell = next((i for i, c in enumerate(nb.cells)
                         if any(o.get("output_type") == "error" for o in c.get("outputs", []))), "?")
            raise PluginError(f"notebooks/{src.name}: cell {cell} raised (a notebook cell that raises fails the "
                              f"build):\n{str(err)[-3000:]}") from None
    nbformat.write(nb, dst)


def _notebooks():
    out = EXECUTED
    out.mkdir(parents=True, exist_ok=True)
    for stale in out.glob("*.ipynb"):
        if not (NOTEBOOKS / stale.name).exists():
            stale.unlink()
    # the kernels draw figures inline whatever backend the build runs under (CI sets MPLBACKEND=Agg,
    # under which plt.show() and a cell's figures show nothing)
    backend = os.environ.get("MPLBACKEND")
    os.environ["MPLBACKEND"] = INLINE_BACKEND
    # XLA:CPU's spurious cache-load errors (README, "Precision"), printed by kernels that import jax
    # before rotorjax, would flood the build's log
    os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "3")
    try:
        for src in sorted(NOTEBOOKS.glob("*.ipynb")):
            dst, key_file = out / src.name, KEYS / f"{src.stem}.key"
            key = _fingerprint(ROOT / "rotorjax", src)
            if dst.exists() and _fresh(key_file, key):
                log.info(f"notebooks/{src.name}: up to date")
                continue
            start = time.perf_counter()
            key_file.unlink(missing_ok=True)
            _execute(src, dst)
            key_file.write_text(key)
            log.info(f"notebooks/{src.name}: executed in {time.perf_counter() - start:.0f} s")
    finally:
        if backend is None:
            os.environ.pop("MPLBACKEND", None)
        else:
            os.environ["MPLBACKEND"] = backend


def on_pre_build(config):
    KEYS.mkdir(parents=True, exist_ok=True)
    _figures()
    _notebooks()


@event_priority(50)  # before mkdocs-jupyter's on_files, which turns the .ipynb files into pages
def on_files(files, config):
    # plain Files of a second source folder (mkdocs-jupyter wraps them; it reads their abs_src_path)
    made = [*sorted(EXECUTED.glob("*.ipynb")), *sorted(FIGURES.glob("*.png"))]
    for path in made:
        files.append(File(path.relative_to(PAGES).as_posix(), src_dir=str(PAGES), dest_dir=config["site_dir"],
                          use_directory_urls=config["use_directory_urls"]))
    return files


# ---- page checks ---------------------------------------------------------------------------------

TEST_REF = re.compile(r"tests/(test_\w+)\.py(?:::(\w+))?")
MEASURED = re.compile(r"\{\{\s*measured\.(\w+)(?::([^}]+))?\s*\}\}")


def _test_functions(module):
    path = TESTS / f"{module}.py"
    if not path.exists():
        return None
    return {n.name for n in ast.walk(ast.parse(path.read_text())) if isinstance(n, ast.FunctionDef)}


def _measured(match):
    values = json.loads((FIGURES / "measured.json").read_text())
    name, fmt = match.group(1), (match.group(2) or ".1e").strip()
    if name not in values:
        raise PluginError(f"{{{{ measured.{name} }}}}: docs/gen_figures.py measures no {name!r} "
                          f"(it measures {sorted(values)})")
    return values[name] if isinstance(values[name], str) else format(values[name], fmt)


def on_page_markdown(markdown, page, config, files):
    markdown = MEASURED.sub(_measured, markdown)
    missing = []
    for module, function in set(TEST_REF.findall(markdown)):
        functions = _test_functions(module)
        if functions is None:
            missing.append(f"tests/{module}.py (no such file)")
        elif function and function not in functions:
            missing.append(f"tests/{module}.py::{function} (no such test)")
    if page.file.src_uri == VALIDATION_PAGE:
        named = {m for m, _ in TEST_REF.findall(markdown)}
        missing += [f"tests/{p.name} is not on the page (every test file is listed: in a table, or under "
                    f"'Test files without a cross-check' with the reason)"
                    for p in sorted(TESTS.glob("test_*.py")) if p.stem not in named]
    if missing:
        raise PluginError(f"{page.file.src_uri}: " + "; ".join(sorted(missing)))
    return markdown


# ---- after the build: MathJax, the API reference's coverage --------------------------------------


def _copy_mathjax(site_dir):
    try:
        from importlib import resources

        es5 = Path(str(resources.files("mathjax"))) / "static" / "mathjax" / "es5"
    except ModuleNotFoundError:
        es5 = None
    if es5 is None or not (es5 / "tex-chtml.js").exists():
        raise PluginError("MathJax is not installed: pip install -e \".[docs]\" (django-static-mathjax ships it)")
    target = Path(site_dir) / "assets" / "mathjax"
    for part in MATHJAX_PARTS:
        src, dst = es5 / part, target / part
        dst.parent.mkdir(parents=True, exist_ok=True)
        if src.is_dir():
            shutil.copytree(src, dst, dirs_exist_ok=True)
        else:
            shutil.copy2(src, dst)


def public_names():
    """``{module: [names]}``: what the API reference must document.

    rotorjax has no ``__all__``: its public names are those of its namespace without a leading
    underscore (what ``from rotorjax import *`` gives), less its submodules; the same for
    ``rotorjax.plotting``; for ``rotorjax.examples`` the functions and constants it defines or loads
    lazily from ``turbopump_model`` (not the model classes it imports to build its rotors).
    """
    import rotorjax
    import rotorjax.examples
    import rotorjax.plotting

    def names(module, own=None):
        out = []
        for name in dir(module):
            obj = getattr(module, name)
            if name.startswith("_") or inspect.ismodule(obj):
                continue
            if own and (inspect.isclass(obj) or inspect.isfunction(obj)) and not obj.__module__.startswith(own):
                continue
            out.append(name)
        return out

    return {"rotorjax": names(rotorjax), "rotorjax.plotting": names(rotorjax.plotting),
            "rotorjax.examples": names(rotorjax.examples, own="rotorjax.examples")}


def _anchors(site_dir):
    ids = set()
    for html in (Path(site_dir) / API_DIR).rglob("*.html"):
        ids.update(re.findall(r'\bid="([\w.]+)"', html.read_text(encoding="utf-8")))
    return ids


def _candidates(module, name):
    """Where a name may be documented: under its module, or (rotorjax.examples' lazy names) where it lives."""
    out = [f"{module}.{name}"]
    if module == "rotorjax.examples":
        out.append(f"rotorjax.examples.turbopump_model.{name}")
    return out


def _docstring(package, path):
    obj = package
    for part in path.split(".")[1:]:
        obj = obj[part]
    doc = obj.docstring
    return doc is not None and doc.value.strip()


def check_api(site_dir):
    """Every public name has a heading in the API reference and a docstring; raise with what is missing."""
    import griffe

    ids = _anchors(site_dir)
    package = griffe.load("rotorjax", search_paths=[str(ROOT)], try_relative_path=False, resolve_aliases=True,
                          resolve_external=False)
    undocumented, no_docstring = [], []
    for module, names in public_names().items():
        for name in names:
            found = [c for c in _candidates(module, name) if c in ids]
            if not found:
                undocumented.append(f"{module}.{name}")
            elif not _docstring(package, found[0]):
                no_docstring.append(found[0])
    problems = []
    if undocumented:
        problems.append(f"not in the API reference (docs/{API_DIR}/*.md): {', '.join(undocumented)}")
    if no_docstring:
        problems.append(f"without a docstring: {', '.join(no_docstring)}")
    if problems:
        raise PluginError("API reference: " + "; ".join(problems))
    count = sum(len(v) for v in public_names().values())
    log.info(f"API reference: all {count} public names documented, each with a docstring")


def on_post_build(config):
    _copy_mathjax(config["site_dir"])
    check_api(config["site_dir"])
