// Listings of abstract paths: the first paths of a planner, each blocked as an exact lasso
// (FirstPaths), and their text (FormatPaths), as `idprtl check --paths` prints them.

#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "idprtl/bmc.h"
#include "idprtl/ltl.h"

namespace idprtl {

PathListing FirstPaths(const Problem& problem, int count, const DiscretePlanner::Options& options) {
  DiscretePlanner planner(problem, options);
  PathListing listing;
  for (int i = 0; i < count; ++i) {
    DiscretePlanner::Result r = planner.Next();
    if (!r.has_path()) {
      listing.end = std::move(r);
      break;
    }
    planner.Block(Counterexample::ExactLasso(*r.path));
    listing.paths.push_back(std::move(*r.path));
  }
  return listing;
}

namespace {
std::string Braced(const Problem& problem, const std::vector<int>& cell) {
  std::string out = "{";
  const std::vector<std::string> names = CellNames(problem, cell);
  for (size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out + "}";
}
}  // namespace

std::string FormatPaths(const Problem& problem, const PathListing& listing) {
  std::ostringstream out;
  for (size_t i = 0; i < listing.paths.size(); ++i) {
    const AbstractPath& p = listing.paths[i];
    out << "path " << i + 1 << ": bound " << p.bound << ", " << p.size()
        << (p.size() == 1 ? " cell" : " cells");
    if (p.loop)
      out << ", loop from cell " << *p.loop << "\n";
    else
      out << ", no loop\n";
    for (int k = 0; k < p.size(); ++k)
      out << "  cell " << k << ": label " << Braced(problem, p.labels[k]) << "; required "
          << Braced(problem, p.required[k]) << "\n";
  }
  if (listing.end) {
    if (listing.end->status == DiscretePlanner::Status::kExhausted)
      out << "no further path up to bound " << listing.end->bound << "\n";
    else
      out << "unknown after " << listing.paths.size() << " paths: " << listing.end->message << "\n";
  }
  return out.str();
}

}  // namespace idprtl
