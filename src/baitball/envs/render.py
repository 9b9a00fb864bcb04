"""``render_mode="rgb_array"``: the current state of one episode as an RGB array;
``render_mode="human"``: the same frame in a window (pygame), drawn after every
``reset`` and ``step`` at the environment's ``render_fps`` (Gymnasium's convention), the
first episode of a vector environment.

Drawn with matplotlib's Agg canvas in the colours of the run figures: the arena, the
obstacles, the food where it is, prey (filled in play, hollow escaped, crosses killed), predators as triangles in
the colour of their state, and a black ring around each learner.
"""

from __future__ import annotations

import numpy as np

from ..models.events import in_play
from ..parameters import Config
from ..engine.state import State


class Renderer:
    """One reusable figure; :meth:`frame` returns an (H, W, 3) uint8 array."""

    def __init__(self, size: int = 480):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        dpi = 100
        self.fig = Figure(figsize=(size / dpi, size / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes((0.0, 0.0, 1.0, 0.94))

    def frame(self, cfg: Config, st: State, b: int, learners: np.ndarray) -> np.ndarray:
        from matplotlib.patches import Rectangle

        from .. import world
        from ..viz.arena import obstacle_patches
        from ..viz.style import ESCAPE_COLOR, FOOD_COLOR, KILL_COLOR, PREY_COLOR, STATE_COLORS

        ax = self.ax
        ax.clear()
        arena = cfg.sim.arena
        N = st.n_prey
        ax.add_patch(Rectangle((-arena, -arena), 2 * arena, 2 * arena, fill=False, lw=0.8,
                               ls="--", ec="0.5"))
        for patch in obstacle_patches(world.obstacles(cfg)):
            ax.add_patch(patch)
        ax.plot(*st.food[b], marker="*", ms=14, color=FOOD_COLOR, ls="none")
        x, alive, esc = st.pos[b, :N], st.alive[b], st.escaped[b]
        live = in_play(alive, esc)
        ax.plot(x[live, 0], x[live, 1], "o", ms=4, color=PREY_COLOR)
        ax.plot(x[alive & esc, 0], x[alive & esc, 1], "o", ms=4, mfc="none", color=ESCAPE_COLOR)
        ax.plot(x[~alive, 0], x[~alive, 1], "x", ms=5, color=KILL_COLOR)
        xp, mode = st.pos[b, N:], st.mode[b]
        for s, c in enumerate(STATE_COLORS):
            sel = mode == s
            ax.plot(xp[sel, 0], xp[sel, 1], "^", ms=7, color=c, ls="none")
        # heading ticks, then a ring around the learners
        head = 0.5 * np.stack([np.cos(st.theta[b]), np.sin(st.theta[b])], axis=-1)
        segs = np.stack([st.pos[b], st.pos[b] + head], axis=1)
        for s in segs:
            ax.plot(s[:, 0], s[:, 1], lw=0.6, color="0.3")
        lp = st.pos[b, learners]
        ax.plot(lp[:, 0], lp[:, 1], "o", ms=12, mfc="none", mec="k", mew=1.0, ls="none")
        lim = arena + 1.5
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        self.fig.suptitle(f"t = {st.t[b]:.1f} s   killed {int((~alive).sum())}   "
                          f"escaped {int(esc.sum())}", fontsize=9, y=0.985)
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        self.fig.clear()


class Window:
    """A pygame window showing (H, W, 3) frames at ``fps`` frames a second."""

    def __init__(self, fps: float):
        import pygame

        self.fps, self.screen = fps, None
        try:
            pygame.display.init()
        except pygame.error as exc:
            raise RuntimeError(f"render_mode: 'human' needs a display ({exc}); use "
                               "'rgb_array'") from None
        self.clock = pygame.time.Clock()

    def show(self, frame: np.ndarray) -> None:
        import pygame

        if self.screen is None:
            self.screen = pygame.display.set_mode(frame.shape[1::-1])
            pygame.display.set_caption("baitball")
        pygame.event.pump()  # the window stays responsive
        self.screen.blit(pygame.surfarray.make_surface(frame.swapaxes(0, 1)), (0, 0))
        pygame.display.flip()
        self.clock.tick(self.fps)

    def close(self) -> None:
        import pygame

        pygame.display.quit()


class Rendering:
    """``render`` and ``close`` of the environments, over their ``core`` and ``cfg``."""

    _renderer: "Renderer | None" = None
    _window: "Window | None" = None

    def _check_render_mode(self, render_mode) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: must be None, 'human' or 'rgb_array', got "
                             f"{render_mode!r}")

    def _frames(self, rows) -> list | None:
        """(H, W, 3) uint8 frames of episodes ``rows``; None without a render mode, and
        with ``"human"``, which shows the first in the window instead."""
        if self.render_mode is None:
            import gymnasium
            gymnasium.logger.warn("render() without render_mode: pass render_mode='rgb_array'")
            return None
        if self.core.st is None:
            raise RuntimeError("render() before reset()")
        if self._renderer is None:
            self._renderer = Renderer()
        if self.render_mode == "human":
            if self._window is None:
                self._window = Window(self.metadata["render_fps"])
            self._window.show(self._renderer.frame(self.cfg, self.core.st, rows[0],
                                                   self.core.vehicles))
            return None
        return [self._renderer.frame(self.cfg, self.core.st, b, self.core.vehicles)
                for b in rows]

    def _render_human(self) -> None:
        """After a reset or a step: draw the window (``render_mode="human"``)."""
        if self.render_mode == "human":
            self.render()

    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._window is not None:
            self._window.close()
            self._window = None
