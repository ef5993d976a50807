#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "idprtl/belief.h"
#include "idprtl/error.h"
#include "idprtl/control.h"
#include "idprtl/plot.h"

namespace idprtl {
namespace {

// Cells get darker tones than the (translucent) regions, so that the two never read alike.
const char* kCellPalette[] = {"#1f3b73", "#b35806", "#1b7837", "#a50026", "#542788",
                              "#01665e", "#8c510a", "#c51b7d", "#4d4d4d", "#2166ac"};
const char* kPalette[] = {"#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#b07aa1",
                          "#76b7b2", "#edc948", "#ff9da7", "#9c755f", "#bab0ac"};

std::string Esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

struct Frame {
  double x0, y0, w, h;        // pixel rectangle
  double lo_x, hi_x, lo_y, hi_y;  // data rectangle
  double X(double v) const { return x0 + (v - lo_x) / (hi_x - lo_x) * w; }
  double Y(double v) const { return y0 + h - (v - lo_y) / (hi_y - lo_y) * h; }
};

std::string F(double v) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(2);
  os << v;
  return os.str();
}

// Clips the rectangle [lx,hx] x [ly,hy] by the half-plane a x + b y <= c (Sutherland-Hodgman).
std::vector<std::pair<double, double>> ClipRect(double lx, double hx, double ly, double hy,
                                                double a, double b, double c) {
  std::vector<std::pair<double, double>> poly = {{lx, ly}, {hx, ly}, {hx, hy}, {lx, hy}}, out;
  for (size_t i = 0; i < poly.size(); ++i) {
    auto p = poly[i], q = poly[(i + 1) % poly.size()];
    double fp = a * p.first + b * p.second - c, fq = a * q.first + b * q.second - c;
    if (fp <= 0) out.push_back(p);
    if ((fp < 0) != (fq < 0) && fp != fq) {
      double t = fp / (fp - fq);
      out.push_back({p.first + t * (q.first - p.first), p.second + t * (q.second - p.second)});
    }
  }
  return out;
}

bool ObservedPositions(const Problem& pb) {
  if (pb.system.n() < 3) return false;
  for (int i = 0; i < 3; ++i) {
    bool seen = false;
    for (int r = 0; r < pb.system.p(); ++r) seen = seen || pb.system.C(r, i) != 0.0;
    if (!seen) return false;
  }
  return true;
}

}  // namespace

std::pair<std::string, std::string> ParseDims(const Problem& pb, const std::string& dims) {
  auto comma = dims.find(',');
  if (comma == std::string::npos)
    throw SpecError("--dims", "", "expected two state names separated by a comma, got '" + dims + "'");
  std::string a = dims.substr(0, comma), b = dims.substr(comma + 1);
  for (const std::string& s : {a, b})
    if (pb.system.StateIndex(s) < 0)
      throw SpecError("--dims", "", "unknown state '" + s + "' (states of " + pb.source + ": " + [&] {
        std::string l;
        for (const auto& n : pb.system.state_names) l += (l.empty() ? "" : ", ") + n;
        return l;
      }() + ")");
  if (a == b) throw SpecError("--dims", "", "the two states must differ");
  return {a, b};
}

std::string PlotSvg(const Problem& pb, const Plan* plan, const PlotOptions& opt) {
  const LinearSystem& sys = pb.system;
  const int n = sys.n();
  // Views as state index pairs; -1 on the x axis means "step".
  std::vector<std::pair<int, int>> views;
  for (const auto& [a, b] : opt.views) {
    int i = sys.StateIndex(a), j = sys.StateIndex(b);
    if (i < 0 || j < 0) throw SpecError("--dims", "", "unknown state '" + (i < 0 ? a : b) + "'");
    views.push_back({i, j});
  }
  if (views.empty()) {
    if (n == 1) views.push_back({-1, 0});
    else if (ObservedPositions(pb)) views = {{0, 1}, {0, 2}};
    else views.push_back({0, 1});
  }
  std::vector<Belief> beliefs;
  if (plan) beliefs = plan->beliefs.empty() ? SimulatePlan(pb, plan->inputs) : plan->beliefs;
  const int H = plan ? plan->steps() : 0;
  const double q = ChanceQuantile(pb.eps);

  const double panel = 460, margin = 50,
               legend_h = 22 * ((pb.predicates.size() + 3) / 4) + 18 * ((opt.cell_names.size() + 3) / 4) + 60;
  const double width = views.size() * (panel + margin) + margin;
  const double height = panel + 2 * margin + legend_h;
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << F(width) << "\" height=\"" << F(height)
    << "\" viewBox=\"0 0 " << F(width) << " " << F(height) << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  std::string title = opt.title.empty() ? pb.name : opt.title;
  o << "<text x=\"" << F(margin) << "\" y=\"22\" font-size=\"15\" font-weight=\"bold\">" << Esc(title) << "</text>\n";
  o << "<text x=\"" << F(margin) << "\" y=\"38\" fill=\"#555\">" << Esc(pb.ReadableFormula()) << "</text>\n";

  for (size_t v = 0; v < views.size(); ++v) {
    // Not a structured binding: the lambdas below capture these, which clang 14 (the fuzz
    // build, tests/fuzz) does not allow for bindings.
    const int ix = views[v].first, iy = views[v].second;
    Frame fr;
    fr.x0 = margin + v * (panel + margin);
    fr.y0 = margin;
    fr.w = panel;
    fr.h = panel;
    if (ix < 0) {
      fr.lo_x = 0;
      fr.hi_x = std::max(1, H);
    } else {
      fr.lo_x = pb.state_bounds.lower(ix);
      fr.hi_x = pb.state_bounds.upper(ix);
    }
    fr.lo_y = pb.state_bounds.lower(iy);
    fr.hi_y = pb.state_bounds.upper(iy);
    if (ix >= 0) {
      // Equal scales on both axes where that keeps the panel a sensible shape.
      const double ratio = (fr.hi_y - fr.lo_y) / (fr.hi_x - fr.lo_x);
      fr.h = panel * std::clamp(ratio, 0.35, 1.0);
      fr.w = fr.h / ratio > panel ? panel : std::max(panel * 0.35, fr.h / ratio);
      fr.y0 = margin + (panel - fr.h);
    }
    // Keep equal scales on both axes for two state axes with comparable ranges.
    o << "<g>\n<rect x=\"" << F(fr.x0) << "\" y=\"" << F(fr.y0) << "\" width=\"" << F(fr.w) << "\" height=\""
      << F(fr.h) << "\" fill=\"#fafafa\" stroke=\"#333\"/>\n";
    // Axes labels and ticks.
    for (int t = 0; t <= 4; ++t) {
      double xv = fr.lo_x + t * (fr.hi_x - fr.lo_x) / 4, yv = fr.lo_y + t * (fr.hi_y - fr.lo_y) / 4;
      o << "<text x=\"" << F(fr.X(xv)) << "\" y=\"" << F(fr.y0 + fr.h + 16) << "\" text-anchor=\"middle\" fill=\"#555\">"
        << F(xv) << "</text>\n";
      o << "<text x=\"" << F(fr.x0 - 6) << "\" y=\"" << F(fr.Y(yv) + 4) << "\" text-anchor=\"end\" fill=\"#555\">" << F(yv)
        << "</text>\n";
    }
    o << "<text x=\"" << F(fr.x0 + fr.w / 2) << "\" y=\"" << F(fr.y0 + fr.h + 34) << "\" text-anchor=\"middle\">"
      << Esc(ix < 0 ? std::string("step") : sys.state_names[ix]) << "</text>\n";
    o << "<text x=\"" << F(fr.x0 - 36) << "\" y=\"" << F(fr.y0 + fr.h / 2) << "\" text-anchor=\"middle\" transform=\"rotate(-90 "
      << F(fr.x0 - 36) << " " << F(fr.y0 + fr.h / 2) << ")\">" << Esc(sys.state_names[iy]) << "</text>\n";
    // Regions.
    o << "<g opacity=\"0.35\">\n";
    for (size_t p = 0; p < pb.predicates.size(); ++p) {
      const Predicate& pr = pb.predicates[p];
      const char* color = kPalette[p % 10];
      if (pr.kind == Predicate::Kind::kBox) {
        auto clampx = [&](double lo, double hi, double blo, double bhi) {
          return std::make_pair(std::max(lo, blo), std::min(hi, bhi));
        };
        auto [x1, x2] = ix < 0 ? std::make_pair(fr.lo_x, fr.hi_x)
                               : clampx(pr.box_lower(ix), pr.box_upper(ix), fr.lo_x, fr.hi_x);
        auto [y1, y2] = clampx(pr.box_lower(iy), pr.box_upper(iy), fr.lo_y, fr.hi_y);
        if (x1 >= x2 || y1 >= y2) continue;
        o << "<rect x=\"" << F(fr.X(x1)) << "\" y=\"" << F(fr.Y(y2)) << "\" width=\"" << F(fr.X(x2) - fr.X(x1))
          << "\" height=\"" << F(fr.Y(y1) - fr.Y(y2)) << "\" fill=\"" << color << "\" stroke=\"" << color
          << "\"><title>" << Esc(pr.name) << "</title></rect>\n";
      } else {
        const Atom& a = pb.atoms[pr.atoms[0]];
        // Only half-spaces that live in the plotted dimensions can be drawn exactly.
        double rest = 0.0;
        for (int k = 0; k < n; ++k)
          if (k != ix && k != iy) rest += std::abs(a.h(k));
        if (rest != 0.0) continue;
        const double hx = ix < 0 ? 0.0 : a.h(ix), hy = a.h(iy);
        auto poly = ClipRect(fr.lo_x, fr.hi_x, fr.lo_y, fr.hi_y, hx, hy, a.a);
        if (poly.size() < 3) continue;
        o << "<polygon points=\"";
        for (auto& [x, y] : poly) o << F(fr.X(x)) << "," << F(fr.Y(y)) << " ";
        o << "\" fill=\"" << color << "\" stroke=\"" << color << "\"><title>" << Esc(pr.name) << "</title></polygon>\n";
      }
    }
    o << "</g>\n";
    // Extra paths (e.g. simulated runs).
    for (const auto& path : opt.extra_paths) {
      o << "<polyline fill=\"none\" stroke=\"#999\" stroke-width=\"0.6\" opacity=\"0.5\" points=\"";
      for (size_t k = 0; k < path.size(); ++k)
        o << F(fr.X(ix < 0 ? double(k) : path[k](ix))) << "," << F(fr.Y(path[k](iy))) << " ";
      o << "\"/>\n";
    }
    if (plan && !beliefs.empty()) {
      // Covariance ellipses at the chance level q: the marginal 2x2 covariance scaled by q.
      // Under closed_loop the a-priori covariance S + D (what the chances are certified on),
      // and lighter and dashed the MLO covariance S, so the difference shows.
      const ChanceModel chance(pb);
      std::vector<Eigen::MatrixXd> estimates;
      if (chance.closed_loop()) estimates = chance.EstimateCovariances(beliefs);
      // Under execution.noise: expected the certified covariance is S~ + D~ (control.h).
      std::vector<Eigen::MatrixXd> certified;
      if (chance.expected_noise()) {
        const ExpectedNoiseCovariances e = ComputeExpectedNoiseCovariances(pb, beliefs);
        for (size_t k = 0; k < e.S.size(); ++k) certified.push_back(e.S[k] + e.D[k]);
      }
      auto ellipse = [&](const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov, int k,
                         const char* color, bool light) {
        if (ix < 0) {
          double sd = std::sqrt(std::max(0.0, cov(iy, iy)));
          o << "<line x1=\"" << F(fr.X(k)) << "\" x2=\"" << F(fr.X(k)) << "\" y1=\"" << F(fr.Y(mean(iy) - q * sd))
            << "\" y2=\"" << F(fr.Y(mean(iy) + q * sd)) << "\" stroke=\"" << color << "\" opacity=\""
            << (light ? "0.25" : "0.5") << "\"/>\n";
          return;
        }
        // The ellipse in pixel coordinates: S_pix = J S J' with J = diag(sx, -sy).
        const double sx = fr.w / (fr.hi_x - fr.lo_x), sy = fr.h / (fr.hi_y - fr.lo_y);
        Eigen::Matrix2d S;
        S << cov(ix, ix) * sx * sx, -cov(ix, iy) * sx * sy, -cov(iy, ix) * sx * sy, cov(iy, iy) * sy * sy;
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
        const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt() * q;
        const Eigen::Vector2d major = es.eigenvectors().col(1);
        const double ang = std::atan2(major(1), major(0)) * 180.0 / M_PI;
        const double cx = fr.X(mean(ix)), cy = fr.Y(mean(iy));
        o << "<ellipse cx=\"" << F(cx) << "\" cy=\"" << F(cy) << "\" rx=\"" << F(ev(1)) << "\" ry=\""
          << F(ev(0)) << "\" transform=\"rotate(" << F(ang) << " " << F(cx) << " " << F(cy)
          << ")\" fill=\"" << color << "\" fill-opacity=\"" << (light ? "0.04" : "0.12") << "\" stroke=\""
          << color << "\" stroke-width=\"0.8\"" << (light ? " stroke-opacity=\"0.45\" stroke-dasharray=\"2,2\"" : "")
          << "/>\n";
      };
      for (int k = 0; k <= H; ++k) {
        const bool mark = k == 0 || k == H || (plan->loop_start && k == *plan->loop_start) ||
                          k % std::max(1, opt.ellipse_every) == 0;
        if (!mark) continue;
        const Belief& b = beliefs[k];
        const int cell = k < (int)plan->cells.size() ? plan->cells[k] : 0;
        const char* color = kCellPalette[cell % 10];
        if (chance.closed_loop()) {
          ellipse(b.mean, b.covariance, k, color, true);
          ellipse(b.mean, certified.empty() ? Eigen::MatrixXd(b.covariance + estimates[k]) : certified[k], k,
                  color, false);
        } else {
          ellipse(b.mean, b.covariance, k, color, false);
        }
      }
      // Mean path, coloured by cell.
      for (int k = 0; k < H; ++k) {
        const int cell = k < (int)plan->cells.size() ? plan->cells[k] : 0;
        auto px = [&](int i) { return ix < 0 ? double(i) : beliefs[i].mean(ix); };
        o << "<line x1=\"" << F(fr.X(px(k))) << "\" y1=\"" << F(fr.Y(beliefs[k].mean(iy))) << "\" x2=\""
          << F(fr.X(px(k + 1))) << "\" y2=\"" << F(fr.Y(beliefs[k + 1].mean(iy))) << "\" stroke=\""
          << kCellPalette[cell % 10] << "\" stroke-width=\"2\"/>\n";
      }
      auto marker = [&](int k, const char* fill, const char* label, double dy) {
        double x = fr.X(ix < 0 ? double(k) : beliefs[k].mean(ix)), y = fr.Y(beliefs[k].mean(iy));
        o << "<circle cx=\"" << F(x) << "\" cy=\"" << F(y) << "\" r=\"4\" fill=\"" << fill
          << "\" stroke=\"black\"/>\n<text x=\"" << F(x + 7) << "\" y=\"" << F(y + dy) << "\">" << label << "</text>\n";
      };
      if (plan->loop_start) marker(*plan->loop_start, "black", "loop", 14);
      marker(0, "white", "start", -7);
    }
    o << "</g>\n";
  }
  // Legend: predicates, then what the marks mean.
  double ly = margin + panel + 56;
  for (size_t p = 0; p < pb.predicates.size(); ++p) {
    double lx = margin + (p % 4) * 170;
    double yy = ly + (p / 4) * 22;
    o << "<rect x=\"" << F(lx) << "\" y=\"" << F(yy - 10) << "\" width=\"14\" height=\"14\" fill=\"" << kPalette[p % 10]
      << "\" opacity=\"0.5\"/><text x=\"" << F(lx + 20) << "\" y=\"" << F(yy + 2) << "\">" << Esc(pb.predicates[p].name)
      << "</text>\n";
  }
  double cy = ly + ((pb.predicates.size() + 3) / 4) * 22 + 4;
  for (size_t c = 0; c < opt.cell_names.size(); ++c) {
    const double lx = margin + (c % 4) * 170, yy = cy + (c / 4) * 18;
    o << "<line x1=\"" << F(lx) << "\" x2=\"" << F(lx + 14) << "\" y1=\"" << F(yy - 4) << "\" y2=\"" << F(yy - 4)
      << "\" stroke=\"" << kCellPalette[c % 10] << "\" stroke-width=\"3\"/><text x=\"" << F(lx + 20) << "\" y=\""
      << F(yy) << "\" font-size=\"11\">cell " << c << ": " << Esc(opt.cell_names[c]) << "</text>\n";
  }
  o << "<text x=\"" << F(margin) << "\" y=\"" << F(height - 10) << "\" fill=\"#555\">"
    << "mean path coloured by discrete cell; ellipses: "
    << (ChanceModel(pb).expected_noise()
            ? "a-priori covariance S~ + D~ (closed loop, expected noise; dashed: MLO S)"
        : pb.execution.closed_loop() ? "a-priori covariance S + D (closed loop; dashed: MLO S)"
                                     : "covariance")
    << " at the chance level q = " << F(q) << " (eps " << pb.eps << ")</text>\n";
  o << "</svg>\n";
  return o.str();
}

}  // namespace idprtl
