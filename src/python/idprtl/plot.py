"""Matplotlib plots of a problem and a plan: what ``idprtl plot`` draws (src/io/svg_plot.cc).

Predicate regions (translucent), the mean path coloured by discrete cell, covariance ellipses at
the chance level q = Phi^-1(1 - eps) every ``ellipse_every`` steps (and at the start, the loop
start and the end), the start (white dot) and the loop start (black dot).

    fig, axes = plt.subplots(1, 2)
    idprtl.plot(problem, result.plan, ax=axes)      # the default views: top and side
    idprtl.plot(problem, result.plan, dims=("px", "py"))
"""
import math
import re

import numpy as np

# The palettes of the SVG plots: cells darker than the (translucent) regions.
CELL_COLOURS = ["#1f3b73", "#b35806", "#1b7837", "#a50026", "#542788",
                "#01665e", "#8c510a", "#c51b7d", "#4d4d4d", "#2166ac"]
REGION_COLOURS = ["#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#b07aa1",
                  "#76b7b2", "#edc948", "#ff9da7", "#9c755f", "#bab0ac"]


def default_views(problem):
    """The views ``idprtl plot`` draws without --dims, as pairs of state indices (-1: step)."""
    n = problem.n
    if n == 1:
        return [(-1, 0)]
    C = problem.C
    if n >= 3 and all(np.any(C[:, i] != 0.0) for i in range(3)):
        return [(0, 1), (0, 2)]  # observed positions: top and side views
    return [(0, 1)]


def _views(problem, dims):
    if dims is None:
        return default_views(problem)
    if isinstance(dims, str):
        dims = [tuple(dims.split(","))]
    elif len(dims) == 2 and all(isinstance(d, (str, int)) for d in dims):
        dims = [tuple(dims)]
    names = list(problem.state_names)
    views = []
    for pair in dims:
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise ValueError("dims: expected pairs of two state names, got %r" % (pair,))
        idx = []
        for d in pair:
            if isinstance(d, int):
                if not 0 <= d < len(names):
                    raise ValueError("dims: state index %d out of range (%d states)" % (d, len(names)))
                idx.append(d)
            elif d in names:
                idx.append(names.index(d))
            else:
                raise ValueError("dims: unknown state '%s' (states of %s: %s)"
                                 % (d, problem.source, ", ".join(names)))
        if idx[0] == idx[1]:
            raise ValueError("dims: the two states must differ")
        views.append(tuple(idx))
    return views


def _clip_rect(lx, hx, ly, hy, a, b, c):
    """The rectangle [lx,hx] x [ly,hy] clipped by a x + b y <= c (Sutherland-Hodgman)."""
    poly = [(lx, ly), (hx, ly), (hx, hy), (lx, hy)]
    out = []
    for i, p in enumerate(poly):
        q = poly[(i + 1) % len(poly)]
        fp = a * p[0] + b * p[1] - c
        fq = a * q[0] + b * q[1] - c
        if fp <= 0:
            out.append(p)
        if (fp < 0) != (fq < 0) and fp != fq:
            t = fp / (fp - fq)
            out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    return out


def used_predicates(problem):
    """The names of the predicates the formula mentions (the others are drawn faint)."""
    words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_.]*", problem.formula_text or problem.formula))
    return {p["name"] for p in problem.predicates if p["name"] in words}


def _cell_label(plan, cell):
    """A legend label of a discrete cell: its atoms (as the plan file names them)."""
    atoms = list(plan.discrete_cells[cell]) if cell < len(plan.discrete_cells) else []
    text = ", ".join(atoms) if atoms else "no atom"
    if len(text) > 28:
        text = text[:26] + "..."
    return "cell %d: %s" % (cell, text)


# Offsets (points) and alignments tried for a label, in order: right-above, right-below,
# left-above, left-below, further above, further below.
_LABEL_PLACES = [((6, 6), "left", "bottom"), ((6, -6), "left", "top"), ((-6, 6), "right", "bottom"),
                 ((-6, -6), "right", "top"), ((6, 18), "left", "bottom"), ((6, -18), "left", "top")]


def _place_labels(ax, marks):
    """Annotates each (text, x, y, gid) of `marks`, the first at its first place and every
    further one at the first place whose box does not overlap the boxes placed before (the
    last place tried stays if none is free). Needs the final limits (called after them)."""
    fig = ax.figure
    renderer = fig.canvas.get_renderer() if hasattr(fig.canvas, "get_renderer") else None
    boxes = []
    for text, x, y, gid in marks:
        chosen = None
        for offset, ha, va in _LABEL_PLACES:
            label = ax.annotate(text, (x, y), xytext=offset, textcoords="offset points", ha=ha, va=va,
                                fontsize=8, zorder=5, gid=gid)
            if renderer is None:
                chosen = label
                break
            box = label.get_window_extent(renderer)
            if not any(box.overlaps(b) for b in boxes):
                chosen = label
                break
            label.remove()
        if chosen is None:  # no free place: the last one
            chosen = ax.annotate(text, (x, y), xytext=_LABEL_PLACES[-1][0], textcoords="offset points",
                                 ha=_LABEL_PLACES[-1][1], va=_LABEL_PLACES[-1][2], fontsize=8, zorder=5,
                                 gid=gid)
        if renderer is not None:
            boxes.append(chosen.get_window_extent(renderer))


def _draw_view(ax, problem, plan, view, ellipse_every, legend, title):
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Ellipse, Polygon, Rectangle

    ix, iy = view
    lower, upper = problem.state_bounds
    steps = plan.steps if plan is not None else 0
    x_lo, x_hi = (0.0, float(max(1, steps))) if ix < 0 else (lower[ix], upper[ix])
    y_lo, y_hi = lower[iy], upper[iy]
    finite = all(math.isfinite(v) for v in (x_lo, x_hi, y_lo, y_hi))
    used = used_predicates(problem)

    # Regions: a translucent fill under the ellipses and an outline above them (below the
    # path), so that a small region stays visible under a large ellipse. Predicates the
    # formula does not mention are drawn faint, dashed, and named so in the legend.
    for k, pred in enumerate(problem.predicates):
        colour = REGION_COLOURS[k % len(REGION_COLOURS)]
        in_formula = pred["name"] in used
        fill = dict(facecolor=colour, edgecolor="none", alpha=0.35 if in_formula else 0.08, zorder=0.5,
                    label=pred["name"] if in_formula else pred["name"] + " (unused)",
                    gid="region" if in_formula else "unused_region")
        outline = dict(fill=False, edgecolor=colour, linewidth=1.4 if in_formula else 0.6,
                       linestyle="-" if in_formula else "--", alpha=1.0 if in_formula else 0.4,
                       zorder=2.5, gid="region_outline")
        if pred["kind"] == "box":
            bx = (x_lo, x_hi) if ix < 0 else (max(pred["lower"][ix], x_lo), min(pred["upper"][ix], x_hi))
            by = (max(pred["lower"][iy], y_lo), min(pred["upper"][iy], y_hi))
            if bx[0] >= bx[1] or by[0] >= by[1] or not finite:
                continue
            for style in (fill, outline):
                ax.add_patch(Rectangle((bx[0], by[0]), bx[1] - bx[0], by[1] - by[0], **style))
        else:
            atom = pred["atoms"][0]
            h = atom["h"]
            # Only half-spaces within the plotted dimensions can be drawn exactly.
            if any(h[k2] != 0.0 for k2 in range(len(h)) if k2 not in (ix, iy)) or not finite:
                continue
            poly = _clip_rect(x_lo, x_hi, y_lo, y_hi, 0.0 if ix < 0 else h[ix], h[iy], atom["a"])
            if len(poly) < 3:
                continue
            for style in (fill, outline):
                ax.add_patch(Polygon(poly, closed=True, **style))

    marks = []
    cell_handles = []
    if plan is not None and plan.means is not None and steps >= 0:
        means, covs = plan.means, plan.covariances
        cells = list(plan.cells) if len(plan.cells) else [0] * (steps + 1)
        q = problem.chance_quantile
        xs = np.arange(steps + 1, dtype=float) if ix < 0 else means[:, ix]
        ys = means[:, iy]
        loop = plan.loop_start
        # Covariance ellipses at the chance level q (the marginal 2 x 2 covariance).
        for k in range(steps + 1):
            if not (k == 0 or k == steps or k == loop or k % max(1, ellipse_every) == 0):
                continue
            colour = CELL_COLOURS[cells[k] % len(CELL_COLOURS)]
            if ix < 0:
                sd = math.sqrt(max(0.0, covs[k, iy, iy]))
                ax.plot([k, k], [ys[k] - q * sd, ys[k] + q * sd], color=colour, alpha=0.5,
                        linewidth=0.8, gid="ellipse", zorder=1)
                continue
            S = covs[k][np.ix_([ix, iy], [ix, iy])]
            vals, vecs = np.linalg.eigh(S)
            vals = np.sqrt(np.maximum(vals, 0.0))
            angle = math.degrees(math.atan2(vecs[1, 1], vecs[0, 1]))
            ax.add_patch(Ellipse((xs[k], ys[k]), 2 * q * vals[1], 2 * q * vals[0], angle=angle,
                                 facecolor=colour, edgecolor=colour, alpha=0.12, linewidth=0.8,
                                 gid="ellipse", zorder=1))
            ax.add_patch(Ellipse((xs[k], ys[k]), 2 * q * vals[1], 2 * q * vals[0], angle=angle,
                                 fill=False, edgecolor=colour, linewidth=0.8, gid="ellipse", zorder=1))
        # The mean path, one segment per step, coloured by the cell of its first belief; the
        # legend has one entry per cell the path visits (its colour and atoms).
        if steps > 0:
            segments = np.stack([np.column_stack([xs[:-1], ys[:-1]]),
                                 np.column_stack([xs[1:], ys[1:]])], axis=1)
            colours = [CELL_COLOURS[cells[k] % len(CELL_COLOURS)] for k in range(steps)]
            ax.add_collection(LineCollection(segments, colors=colours, linewidths=2, zorder=3,
                                             gid="mean_path"))
            if len(plan.cells):
                for c in dict.fromkeys(cells[:steps]):  # in the order of the path
                    cell_handles.append(Line2D([], [], color=CELL_COLOURS[c % len(CELL_COLOURS)], linewidth=2,
                                               label=_cell_label(plan, c), gid="cell_legend"))
            else:  # a plan file without cells: one colour
                cell_handles.append(Line2D([], [], color=CELL_COLOURS[0], linewidth=2, label="mean path",
                                           gid="cell_legend"))
        ax.plot([xs[0]], [ys[0]], "o", markerfacecolor="white", markeredgecolor="black", zorder=4,
                gid="start")
        marks.append(("start" if loop != 0 else "start, loop", xs[0], ys[0], "start_label"))
        if loop is not None:
            ax.plot([xs[loop]], [ys[loop]], "o", markerfacecolor="black", markeredgecolor="black",
                    zorder=4, gid="loop")
            if loop != 0:
                marks.append(("loop", xs[loop], ys[loop], "loop_label"))

    names = list(problem.state_names)
    ax.set_xlabel("step" if ix < 0 else names[ix])
    ax.set_ylabel(names[iy])
    if finite:
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(y_lo, y_hi)
        if ix >= 0 and 0.35 <= (y_hi - y_lo) / (x_hi - x_lo) <= 1 / 0.35:
            ax.set_aspect("equal", adjustable="box")
    else:
        ax.autoscale_view()
    if ax.get_aspect() == "equal":
        ax.apply_aspect()  # the final box, so that the labels' extents are the drawn ones
    _place_labels(ax, marks)
    if title:
        ax.set_title(title, fontsize=10)
    if legend:
        handles, _ = ax.get_legend_handles_labels()
        ax.legend(handles=handles + cell_handles, fontsize=7, loc="best", framealpha=0.7)


def plot(problem, plan, ax=None, dims=None, ellipse_every=4, legend=True, title=None):
    """Draws `plan` (a Plan, or None for the regions only) over `problem`'s regions.

    ax: None (a new figure with one Axes per view), one Axes (one view: `dims` or the first
    default view), or a sequence of Axes (one per view). dims: "px,py", ("px", "py") or a
    list of such pairs (state names or indices); default: the views of ``idprtl plot``.
    Returns the Axes (a list of them when there are several views). A plan made for another
    spec, or one that does not fit this spec, raises SpecError."""
    from . import _idprtl, api
    api._check_problem("plot", problem)
    if plan is not None:
        api._check_plan("plot", plan)
        _idprtl.check_plan(problem, plan)
    ellipse_every = api._check_int("plot", "ellipse_every", ellipse_every, 0)
    legend = api._check_bool("plot", "legend", legend)
    if title is not None:
        api._check_str("plot", "title", title)
    if dims is not None and not isinstance(dims, (str, list, tuple)):
        raise TypeError("plot: dims must be None, \"px,py\", a pair or a list of pairs, not %s"
                        % type(dims).__name__)
    views = _views(problem, dims)
    if plan is not None and plan.means is None:  # a plan file without beliefs: compute them
        from . import Plan
        plan = Plan(problem, plan.inputs, plan.loop_start)
    if ax is None:
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, len(views), figsize=(5.5 * len(views), 5.2), squeeze=False)
        axes = list(axes[0])
    elif hasattr(ax, "plot"):
        axes = [ax]
        views = views[:1]
    else:
        axes = list(np.ravel(ax))
        if len(axes) < len(views):
            raise ValueError("plot: %d views need %d Axes, got %d" % (len(views), len(views), len(axes)))
        axes = axes[:len(views)]
        for a in axes:
            if not hasattr(a, "plot"):
                raise TypeError("plot: ax must be None, a matplotlib Axes or a sequence of them, "
                                "not a sequence holding %s" % type(a).__name__)
    if title is None:
        title = problem.name + ("" if plan is not None else " (regions)")
    names = list(problem.state_names)
    for a, view in zip(axes, views):
        # Every view gets the legend and a title; with several views the title names the view.
        view_title = title
        if len(views) > 1:
            view_title = "%s: %s-%s" % (title, "step" if view[0] < 0 else names[view[0]], names[view[1]])
        _draw_view(a, problem, plan, view, ellipse_every, legend, view_title)
    return axes[0] if len(axes) == 1 else axes
