import ast
import importlib.metadata
import pathlib

import bsc_gym

PKG = pathlib.Path(bsc_gym.__file__).parent
SHARED = PKG / "shared_control"


def test_version_matches_metadata():
    assert bsc_gym.__version__ == importlib.metadata.version("bsc_gym")


def test_py_typed_shipped():
    assert (PKG / "py.typed").is_file()


def test_layout_has_design_subpackages():
    for sub in ("envs", "human_models", "wrappers", "shared_control"):
        assert (PKG / sub / "__init__.py").is_file(), sub
    for sub in ("learning", "intent", "blending", "adjustment"):
        assert (SHARED / sub / "__init__.py").is_file(), sub


def _module_level_imports(path: pathlib.Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in tree.body:  # module level only: lazy imports inside functions are allowed
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_shared_control_is_numpy_only():
    offenders = {}
    for path in SHARED.rglob("*.py"):
        third_party = _module_level_imports(path) - {"numpy", "__future__", "math", "json",
                                                     "dataclasses", "typing", "os", "pathlib",
                                                     "collections", "functools"}
        if third_party:
            offenders[str(path.relative_to(PKG))] = third_party
    assert offenders == {}


def test_shared_control_never_mentions_gymnasium_or_plan():
    for path in SHARED.rglob("*.py"):
        text = path.read_text()
        assert "import gymnasium" not in text and "from gymnasium" not in text, path
        assert ".plan(" not in text, path
