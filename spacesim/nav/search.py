"""The search prompt of the window (``/``): type a name, Enter makes it the target, Esc cancels. No GL.

The window feeds characters (GLFW's char callback) and the Enter/Backspace/Esc keys; while the prompt is
open every other key goes to it, not to the flight. Enter resolves the text with the same resolver as
``shot --look`` (:mod:`spacesim.nav.resolve`): a star becomes the target (``Simulation.set_target``, recorded),
a direction or a point is turned to by the window; what cannot be resolved keeps the prompt open and says
why, with the closest names. :meth:`SearchPrompt.lines` is what the HUD shows: the prompt and the names
the text begins (brightest first).

>>> from spacesim.nav.resolve import Resolver
>>> p = SearchPrompt(Resolver({27989: "Betelgeuse", 24436: "Rigel"}, brightness={24436: 0.1, 27989: 0.4}))
>>> p.open(); p.type("b"); p.type("e"); p.lines()
['find: be_', '  Betelgeuse']
>>> p.accept().hip, p.active
(27989, False)
"""
from __future__ import annotations

from spacesim.core.errors import UsageError
from spacesim.nav.resolve import Resolver, Target

__all__ = ["MAX_LENGTH", "SearchPrompt"]

MAX_LENGTH = 64


class SearchPrompt:
    def __init__(self, resolver: Resolver) -> None:
        self.resolver = resolver
        self.active = False
        self.text = ""
        self.error: str | None = None

    def open(self) -> None:
        self.active, self.text, self.error = True, "", None

    def cancel(self) -> None:
        self.active, self.text, self.error = False, "", None

    def type(self, chars: str) -> None:
        if self.active:
            self.text = (self.text + "".join(c for c in chars if c.isprintable()))[:MAX_LENGTH]
            self.error = None

    def backspace(self) -> None:
        if self.active:
            self.text = self.text[:-1]
            self.error = None

    def accept(self) -> Target | None:
        """Resolve the text: the target (the prompt closes), or None with :attr:`error` set (it stays open)."""
        if not self.active:
            return None
        try:
            target = self.resolver.resolve(self.text)
        except UsageError as e:
            self.error = str(e)
            return None
        self.cancel()
        return target

    def lines(self, hints: int = 4) -> list[str]:
        """The prompt line, then the error or the completions."""
        if not self.active:
            return []
        out = [f"find: {self.text}_"]
        if self.error:
            out.append(f"  {self.error}")
        else:
            out += [f"  {name}" for name in self.resolver.completions(self.text, hints)]
        return out
