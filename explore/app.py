"""The ipywidgets app of ``ds.explore``: sliders (parameters, the scenario's
inputs, the duration), the backend, Pin, Save, the figures and the 3D view.
Every widget drives the :class:`~.controller.Explorer`; the app only shows what
it says.  A slider reports on release (``continuous_update=False``) and the run
starts after a short quiet time (:class:`Debounce`), so that several quick
changes (keys held down, two sliders moved) make one run."""
from __future__ import annotations

import asyncio
import html
import time
from collections.abc import Callable

from .controller import BACKENDS, Explorer, Outcome
from .figures import FIGURES, player_html
from .renderer import Renderer

DEBOUNCE = 0.15          # [s] quiet time after the last change before the run starts
REFUSED = "#c62828"      # the handle colour of a slider whose value was refused


def _running_loop() -> asyncio.AbstractEventLoop | None:
    try:
        return asyncio.get_running_loop()
    except RuntimeError:
        return None


class Debounce:
    """``debounce()`` calls ``action`` once ``delay`` seconds after the last call
    (on the kernel's event loop); at once where there is no running loop or no delay."""

    def __init__(self, delay: float, action: Callable[[], object]):
        self.delay, self.action = delay, action
        self._pending: asyncio.TimerHandle | None = None

    def __call__(self) -> None:
        if self._pending is not None:
            self._pending.cancel()
            self._pending = None
        loop = _running_loop()
        if self.delay <= 0 or loop is None:
            self.action()
            return
        self._pending = loop.call_later(self.delay, self._fire)

    def _fire(self) -> None:
        self._pending = None
        self.action()


class ExploreApp:
    """The app (shown when it is the value of a notebook cell): ``explorer`` (the
    logic), ``sliders`` (control name -> slider), ``figures`` (name -> image),
    ``view`` (the 3D player's output area), ``status``; ``timings`` of the last
    update [s] (``run``, ``figures``, ``view``, ``total``; ``first_figure``: from the
    update's start to the first figure's image replaced, the trajectory of the first tab)."""

    def __init__(self, explorer: Explorer, debounce: float = DEBOUNCE, view: bool = True, parallel: bool = True):
        try:
            import ipywidgets
        except ImportError:
            raise ImportError("ds.explore needs ipywidgets: pip install 'dualsteer[explore]'") from None
        self.explorer = explorer
        self.renderer = Renderer(parallel)
        self.timings: dict[str, float] = {}
        self.updates = 0
        self._started = 0.0
        self._debounce = Debounce(debounce, self.update)
        self._make_controls(ipywidgets)
        self._make_outputs(ipywidgets, view)
        self.widget = self._layout(ipywidgets)
        self.update()

    def _make_controls(self, w) -> None:
        """A slider per control, the backend menu, Pin, Clear pins, Save and its folder, the status line."""
        self.sliders = {}
        for name, c in self.explorer.controls.items():
            slider = w.FloatSlider(value=c.value, min=c.low, max=c.high, step=c.step, description=c.label,
                                   continuous_update=False, readout_format=".4g", tooltip=c.doc,
                                   style={"description_width": "19em"}, layout=w.Layout(width="38em"))
            slider.add_class("dualsteer-explore-control")
            slider.observe(lambda change, name=name: self._changed(name, change["new"]), names="value")
            self.sliders[name] = slider
        self.backend = w.Dropdown(options=BACKENDS, value=self.explorer.backend, description="backend")
        self.backend.observe(lambda change: self._backend(change["new"]), names="value")
        self.pin_button = w.Button(description="Pin", tooltip="keep this run on the figures for comparison")
        self.clear_button = w.Button(description="Clear pins")
        self.save_button = w.Button(description="Save", tooltip="the variant (extends file) and the run folder")
        self.folder = w.Text(value=f"results/explore-{self.explorer.base_table.get('name', 'run')}",
                             description="folder")
        self.force = w.Checkbox(value=False, description="force", indent=False)
        self.pin_button.on_click(lambda _: self.pin())
        self.clear_button.on_click(lambda _: self.clear_pins())
        self.save_button.on_click(lambda _: self.save())
        self.status = w.HTML()
        self.status.add_class("dualsteer-explore-status")

    def _make_outputs(self, w, view: bool) -> None:
        """An image per figure and the 3D view's output area with its switch."""
        self.figures = {name: w.Image(format="svg+xml", layout=w.Layout(width="100%")) for name in FIGURES}
        for name, image in self.figures.items():
            image.add_class(f"dualsteer-explore-{name}")
        self.show_view = w.Checkbox(value=view, description="3D view", indent=False)
        self.view = w.Output(layout=w.Layout(width="100%"))
        self.show_view.observe(lambda change: self._draw_view(), names="value")

    def _layout(self, w):
        """The controls in a column (grouped by kind) beside a tab per figure and the 3D view."""
        column = []
        for title, kind in (("parameters", "parameter"), ("inputs", "input"), ("duration", "duration")):
            group = [s for n, s in self.sliders.items() if self.explorer.controls[n].kind == kind]
            if group:
                column += [w.HTML(f"<b>{title}</b>"), *group]
        column += [self.backend, w.HBox([self.pin_button, self.clear_button]),
                   w.HBox([self.save_button, self.folder, self.force]), self.status]
        tabs = w.Tab(children=[self.figures[n] for n in FIGURES] + [w.VBox([self.show_view, self.view])])
        for k, title in enumerate([*FIGURES, "3D view"]):
            tabs.set_title(k, title)
        box = w.HBox([w.VBox(column, layout=w.Layout(min_width="40em")), tabs])
        box.add_class("dualsteer-explore")
        return box

    # -- what the widgets call --------------------------------------------------------------

    def _changed(self, name: str, value: float) -> None:
        refused = self.explorer.set(name, value)
        slider = self.sliders[name]
        if refused:
            slider.style.handle_color = REFUSED
            self._say(f"refused, not run: {refused}", error=True)
            return
        slider.style.handle_color = None
        self._debounce()

    def _backend(self, backend: str) -> None:
        self.explorer.set_backend(backend)
        self._debounce()

    def update(self) -> Outcome:
        """Run with the accepted values and redraw (the last good figures stay when it fails)."""
        tic = self._started = time.perf_counter()
        self.timings = {}
        outcome = self.explorer.run()
        ran = time.perf_counter()
        if outcome.ok:
            self._draw_figures()
        drawn = time.perf_counter()
        if outcome.ok:
            self._draw_view()
            self._in_idle_time()
        self.timings.update({"run": ran - tic, "figures": drawn - ran, "view": time.perf_counter() - drawn,
                             "total": time.perf_counter() - tic})
        self.updates += 1
        if outcome.ok:
            run = outcome.run
            assert run is not None
            note = f"; {html.escape(outcome.message)}" if outcome.message else ""
            self._say(f"run {run.number} ({run.backend}): {run.result.t[-1]:.2f} s simulated in {run.wall:.2f} s, "
                      f"figures in {self.timings['figures']:.2f} s{note}")
        else:
            self._say(f"run failed, the figures show the last good run: {outcome.message}", error=True)
        return outcome

    def _draw_figures(self) -> None:
        """Each figure's image replaced as soon as it is drawn (the first tab's first)."""
        drawn = set()
        for name, svg in self.renderer.each(self.explorer.labelled()):
            self.figures[name].value = svg
            if not drawn:
                self.timings["first_figure"] = time.perf_counter() - self._started
            drawn.add(name)
        for name in set(self.figures) - drawn:          # nothing to show for this run
            self.figures[name].value = b""

    def _in_idle_time(self) -> None:
        """Make the next figures ahead, one a turn of the kernel's event loop (a
        slider moved meanwhile is handled between two); nothing without a loop
        (call :meth:`prepare`)."""
        loop = _running_loop()
        if loop is None:
            return
        steps = self.renderer.prepare(self.explorer.labelled())

        def step():
            if next(steps, None) is not None:
                loop.call_soon(step)
        loop.call_soon(step)

    def prepare(self) -> None:
        """Make the next figures ahead now (what idle time does in a kernel)."""
        for _ in self.renderer.prepare(self.explorer.labelled()):
            pass

    def close(self) -> None:
        """End the app's figure worker (the widgets stay as they are)."""
        self.renderer.close()

    def _draw_view(self) -> None:
        run = self.explorer.current
        if not self.show_view.value or run is None:
            self.view.outputs = ()
            return
        self.view.outputs = ({"output_type": "display_data", "metadata": {},
                              "data": {"text/html": player_html(run.result),
                                       "text/plain": f"3D view of run {run.number}"}},)

    def pin(self) -> None:
        if self.explorer.current is None:
            self._say("nothing to pin yet", error=True)
            return
        run = self.explorer.pin()
        self._draw_figures()
        self._say(f"pinned run {run.number}; {len(self.explorer.pins)} pinned")

    def clear_pins(self) -> None:
        self.explorer.unpin()
        self._draw_figures()
        self._say("no runs pinned")

    def save(self) -> None:
        from dualsteer.runtime.errors import InputError
        try:
            folder = self.explorer.save(self.folder.value, force=self.force.value)
        except InputError as exc:
            self._say(f"not saved: {exc}", error=True)
            return
        self._say(f"saved the run and variant.toml in {html.escape(str(folder))}")

    def _say(self, text: str, error: bool = False) -> None:
        colour = REFUSED if error else "#1b5e20"
        self.status.value = f'<span style="color:{colour}">{html.escape(text) if error else text}</span>'

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)


def explore(scenario, params=None, vary=None, backend: str = "numba", debounce: float = DEBOUNCE,
            view: bool = True, parallel: bool = True) -> ExploreApp:
    """The exploration app of ``scenario`` (a file, a bundled name or a table of
    scenario keys): sliders for the parameters in ``vary`` (key or ``key[i]`` ->
    None, (low, high) or (low, high, step); or a list of keys) and for the
    scenario's inputs and duration; runs once, then again when a value changes.
    ``params``: a file, a bundled name or a ParameterSet (default: the
    scenario's); ``view``: draw the 3D player after each run; ``parallel``: draw
    half of the figures in a second process (:mod:`.renderer`)."""
    return ExploreApp(Explorer.of(scenario, params, vary, backend), debounce=debounce, view=view,
                      parallel=parallel)
