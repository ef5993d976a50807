"""Rich display in Jupyter: ``Result._repr_html_`` and ``Plan._repr_html_`` (docs/python.md).

A Result shows its status, message, the plan's steps and loop, the solve's time, iterations
and bound, and (``infeasible``) the proof's tag and detail; a Plan shows its steps, loop,
sizes and spec. A plan that knows its problem (``Plan.problem``: from ``solve`` or
``Plan(problem, ...)``, or unpickled from one of them) is also drawn inline by
``idprtl.plot``, as a PNG data URI; a plan read from a file is not (it has no problem:
``idprtl.plot(problem, plan)`` draws it).
"""
import base64
import html
import io

_STYLE = ("border-collapse:collapse;font-size:12px;margin:2px 0;"
          "font-family:var(--jp-ui-font-family, sans-serif)")
_STATUS_COLOURS = {"feasible": "#1b7837", "infeasible": "#a50026", "unknown": "#8c510a"}


def _rows(pairs):
    cells = "".join('<tr><th style="text-align:left;padding:1px 8px 1px 0">%s</th>'
                    '<td style="text-align:left;padding:1px 0">%s</td></tr>'
                    % (html.escape(k), html.escape(str(v))) for k, v in pairs)
    return '<table style="%s">%s</table>' % (_STYLE, cells)


def _loop_text(plan):
    return "no loop" if plan.loop_start is None else "from step %d" % plan.loop_start


def plan_png(plan, dpi=72):
    """The plot of ``plan`` over ``plan.problem`` as PNG bytes (matplotlib's Agg, no pyplot:
    no figure is left open); None when the plan has no problem or matplotlib is missing."""
    problem = plan.problem
    if problem is None:
        return None
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return None
    from .plot import default_views, plot
    views = len(default_views(problem))
    fig = Figure(figsize=(4.6 * views, 4.4))
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, views, squeeze=False)[0]
    plot(problem, plan, ax=list(axes) if views > 1 else axes[0])
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _image(plan):
    png = plan_png(plan)
    if png is None:
        return ""
    return ('<img alt="plan of %s" src="data:image/png;base64,%s"/>'
            % (html.escape(plan.spec, quote=True), base64.b64encode(png).decode("ascii")))


def _plan_pairs(plan):
    inputs = plan.inputs
    pairs = [("steps", plan.steps), ("loop", _loop_text(plan)),
             ("inputs", "%d x %d" % inputs.shape)]
    if plan.means is not None:
        pairs.append(("states", plan.means.shape[1]))
    pairs.append(("spec", plan.spec))
    if plan.problem is None:
        pairs.append(("plot", "idprtl.plot(problem, plan) (read from a file: no problem)"))
    return pairs


def plan_html(self):
    """HTML for Jupyter: the plan's figures and, when it knows its problem, its plot."""
    return ('<div class="idprtl-plan"><b>idprtl.Plan</b>%s%s</div>'
            % (_rows(_plan_pairs(self)), _image(self)))


def result_html(self):
    """HTML for Jupyter: status, message, steps, loop, time, iterations, bound, proof; and the
    plan's plot when there is a plan."""
    stats = self.statistics
    colour = _STATUS_COLOURS.get(self.status, "black")
    pairs = [("message", self.message)]
    plan = self.plan
    if plan is not None:
        pairs += [("steps", plan.steps), ("loop", _loop_text(plan))]
    pairs += [("time", "%.3g s" % stats["total_seconds"]), ("iterations", stats["iterations"]),
              ("bound", stats["bound"])]
    cert = getattr(self, "statistical_certificate", None)
    if cert is not None:
        one = cert["task_success_one_lap"]
        pairs.append(("flown task success", "%.3f [%.3f, %.3f] one lap, %d runs" % (
            one["fraction"], one["ci95"][0], one["ci95"][1], cert["runs"])))
    if self.proof:
        pairs.append(("proof", self.proof + (": " + self.proof_detail if self.proof_detail else "")))
    head = ('<b>idprtl.Result</b> <span style="color:%s;font-weight:bold">%s</span>'
            % (colour, html.escape(self.status)))
    return '<div class="idprtl-result">%s%s%s</div>' % (
        head, _rows(pairs), _image(plan) if plan is not None else "")
