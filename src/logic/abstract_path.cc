#include "idprtl/abstract_path.h"

namespace idprtl {

std::vector<std::string> CellNames(const Problem& problem, const std::vector<int>& cell) {
  std::vector<std::string> out;
  out.reserve(cell.size());
  for (int node : cell) out.push_back(problem.NodeString(node));
  return out;
}

}  // namespace idprtl
