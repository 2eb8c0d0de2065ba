"""The README's library session runs as written (doctest), so the example a newcomer copies stays true."""
import doctest

from tests.conftest import ROOT


def test_readme_session(monkeypatch):
    monkeypatch.chdir(ROOT)  # the session loads problems/… relative to the checkout
    result = doctest.testfile(str(ROOT / "README.md"), module_relative=False,
                              optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 5 and result.failed == 0
