#include <muParser.h>

#include <cmath>
#include <sstream>

#include "idprtl/error.h"
#include "idprtl/problem.h"

namespace idprtl {
namespace {
// An expression as quoted in messages: long ones are cut, so a message stays one readable line.
std::string Quote(const std::string& expression) {
  constexpr size_t kShown = 60;
  std::string quoted = "'";
  if (expression.size() <= kShown) return quoted + expression + "'";
  quoted += expression.substr(0, kShown);
  quoted += "...' (" + std::to_string(expression.size()) + " characters)";
  return quoted;
}
}  // namespace

// Each distinct expression is compiled once by muParser and bound to one buffer of state
// values; identical expressions (the common case of a shared camera model) are evaluated once.
struct NoiseModel::Impl {
  int p = 0;
  bool state_dependent = false;
  Eigen::MatrixXd constant;               // constant model
  std::vector<std::string> expressions;   // per diagonal entry
  std::vector<std::string> state_names;
  std::string file, key;
  std::vector<int> entry_to_parser;       // diagonal entry -> parser index
  std::vector<std::unique_ptr<mu::Parser>> parsers;
  std::vector<double> parser_values;
  mutable std::vector<double> vars;       // bound to the parsers

  void Compile() {
    vars.assign(state_names.size(), 0.0);
    parsers.clear();
    entry_to_parser.assign(expressions.size(), -1);
    std::vector<std::string> distinct;
    for (size_t i = 0; i < expressions.size(); ++i) {
      int found = -1;
      for (size_t j = 0; j < distinct.size(); ++j)
        if (distinct[j] == expressions[i]) found = static_cast<int>(j);
      if (found < 0) {
        found = static_cast<int>(distinct.size());
        distinct.push_back(expressions[i]);
        auto parser = std::make_unique<mu::Parser>();
        const std::string where = key + "[" + std::to_string(i) + "]";
        for (size_t s = 0; s < state_names.size(); ++s) {
          try {
            parser->DefineVar(state_names[s], &vars[s]);
          } catch (const mu::Parser::exception_type& e) {
            std::string reason = "state '";
            reason += state_names[s];
            reason += "' cannot be a variable of noise expressions (muParser: ";
            reason += e.GetMsg();
            reason += "); rename it";
            throw SpecError(file, key, reason);
          }
        }
        // muParser also knows assignments (`=`, `+=`, ...), which would overwrite the state
        // buffer, and comma-separated lists; neither is an expression of the contract.
        const std::string& ex = expressions[i];
        for (size_t c = 0; c < ex.size(); ++c) {
          const bool comparison = (c > 0 && std::string("<>!=").find(ex[c - 1]) != std::string::npos) ||
                                  (c + 1 < ex.size() && ex[c + 1] == '=');
          if (ex[c] != '=' || comparison) continue;
          std::string op = "=";
          if (c > 0 && std::string("+-*/").find(ex[c - 1]) != std::string::npos) op.insert(0, 1, ex[c - 1]);
          throw SpecError(file, where, "bad expression " + Quote(ex) + ": assignment ('" + op + "') is not allowed");
        }
        try {
          parser->SetExpr(expressions[i]);
          parser->Eval();  // parses now, so errors surface at load time
          if (parser->GetNumResults() != 1)
            throw SpecError(file, where, "bad expression " + Quote(ex) + ": expected one value, got " +
                                             std::to_string(parser->GetNumResults()) +
                                             " comma-separated values");
        } catch (const mu::Parser::exception_type& e) {
          std::string reason;
          if (e.GetCode() == mu::ecUNASSIGNABLE_TOKEN && !e.GetToken().empty() &&
              (std::isalpha(static_cast<unsigned char>(e.GetToken()[0])) || e.GetToken()[0] == '_'))
          {
            // A name followed by '(' is a call of a function muParser does not know.
            size_t after = static_cast<size_t>(e.GetPos()) + e.GetToken().size();
            while (after < ex.size() && std::isspace(static_cast<unsigned char>(ex[after]))) ++after;
            if (after < ex.size() && ex[after] == '(')
              reason = "unknown function '" + e.GetToken() +
                       "' (functions: min, max, abs, sqrt, exp, log and muParser's built-ins)";
            else
              reason = "unknown variable '" + e.GetToken() + "' (variables are the state names)";
          }
          else
            reason = e.GetMsg();
          throw SpecError(file, where, "bad expression " + Quote(ex) + ": " + reason);
        }
        parsers.push_back(std::move(parser));
      }
      entry_to_parser[i] = found;
    }
    parser_values.assign(parsers.size(), 0.0);
  }
};

NoiseModel::NoiseModel() : impl_(std::make_unique<Impl>()) {}

NoiseModel::NoiseModel(Eigen::MatrixXd constant) : impl_(std::make_unique<Impl>()) {
  impl_->p = static_cast<int>(constant.rows());
  impl_->constant = std::move(constant);
}

NoiseModel::NoiseModel(const std::vector<std::string>& diagonal_expressions,
                       const std::vector<std::string>& state_names, const std::string& file,
                       const std::string& key)
    : impl_(std::make_unique<Impl>()) {
  impl_->p = static_cast<int>(diagonal_expressions.size());
  impl_->state_dependent = true;
  impl_->expressions = diagonal_expressions;
  impl_->state_names = state_names;
  impl_->file = file;
  impl_->key = key;
  impl_->Compile();
}

NoiseModel::NoiseModel(const NoiseModel& other) : impl_(std::make_unique<Impl>()) {
  *this = other;
}

NoiseModel& NoiseModel::operator=(const NoiseModel& other) {
  if (this == &other) return *this;
  auto impl = std::make_unique<Impl>();
  impl->p = other.impl_->p;
  impl->state_dependent = other.impl_->state_dependent;
  impl->constant = other.impl_->constant;
  impl->expressions = other.impl_->expressions;
  impl->state_names = other.impl_->state_names;
  impl->file = other.impl_->file;
  impl->key = other.impl_->key;
  if (impl->state_dependent) impl->Compile();
  impl_ = std::move(impl);
  return *this;
}

NoiseModel::NoiseModel(NoiseModel&&) noexcept = default;
NoiseModel& NoiseModel::operator=(NoiseModel&&) noexcept = default;
NoiseModel::~NoiseModel() = default;

int NoiseModel::dim() const { return impl_->p; }
bool NoiseModel::state_dependent() const { return impl_->state_dependent; }
const std::vector<std::string>& NoiseModel::expressions() const { return impl_->expressions; }

std::vector<int> NoiseModel::ExpressionStates(int entry) const {
  const Impl& im = *impl_;
  std::vector<int> out;
  if (!im.state_dependent) return out;
  // A parser of its own (GetUsedVar re-parses), with every state defined.
  std::vector<double> buffer(im.state_names.size(), 0.0);
  mu::Parser parser;
  for (size_t s = 0; s < im.state_names.size(); ++s) parser.DefineVar(im.state_names[s], &buffer[s]);
  parser.SetExpr(im.expressions.at(static_cast<size_t>(entry)));
  const mu::varmap_type& used = parser.GetUsedVar();
  for (size_t s = 0; s < im.state_names.size(); ++s)
    if (used.count(im.state_names[s])) out.push_back(static_cast<int>(s));
  return out;
}

void NoiseModel::Evaluate(const Eigen::VectorXd& x, Eigen::MatrixXd* W) const {
  const Impl& im = *impl_;
  if (!im.state_dependent) {
    *W = im.constant;
    return;
  }
  for (size_t s = 0; s < im.vars.size(); ++s) im.vars[s] = x(static_cast<Eigen::Index>(s));
  W->setZero(im.p, im.p);
  auto& values = const_cast<std::vector<double>&>(im.parser_values);
  for (size_t j = 0; j < im.parsers.size(); ++j) {
    try {
      values[j] = im.parsers[j]->Eval();
    } catch (const mu::Parser::exception_type& e) {
      values[j] = std::nan("");
    }
  }
  for (int i = 0; i < im.p; ++i) {
    const double v = values[im.entry_to_parser[i]];
    if (!(std::isfinite(v) && v > 0.0)) {
      std::ostringstream os;
      os.precision(6);
      os << "expression " << Quote(im.expressions[i]) << " gives variance ";
      if (std::isnan(v))
        os << "nan";  // not "-nan": the sign of a NaN means nothing to the user
      else
        os << v;
      os << " ("
         << (std::isfinite(v) ? "not positive" : "not finite") << ") at state (";
      for (size_t s = 0; s < im.state_names.size(); ++s)
        os << (s ? ", " : "") << im.state_names[s] << "=" << x(static_cast<Eigen::Index>(s));
      os << ")";
      throw SpecError(im.file, im.key + "[" + std::to_string(i) + "]", os.str());
    }
    (*W)(i, i) = v;
  }
}

Eigen::MatrixXd NoiseModel::Evaluate(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd W;
  Evaluate(x, &W);
  return W;
}

}  // namespace idprtl
