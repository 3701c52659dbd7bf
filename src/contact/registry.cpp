#include "contact/registry.hpp"

#include <sstream>
#include <stdexcept>

namespace grainlab::contact {

namespace {
template <class Variant, class Model>
constexpr bool is(const Variant& v) { return std::holds_alternative<Model>(v); }
}  // namespace

const std::vector<Slot>& registry() {
  static const std::vector<Slot> slots = {
      {"normal",
       {{"hertz", "Hertz: F = 4/3 E* sqrt(R*) d^1.5", [](ContactLaw& l) { l.normal = normal::Hertz{}; },
         "youngs_modulus", &Material::youngs_modulus},
        {"linear", "linear spring: F = kn d", [](ContactLaw& l) { l.normal = normal::Linear{}; }, "normal_stiffness",
         &Material::normal_stiffness}}},
      {"damping",
       {{"restitution", "dashpot calibrated to reproduce the restitution with the chosen normal law",
         [](ContactLaw& l) { l.damping = DampingModel::Restitution; }, nullptr, nullptr},
        {"none", "no dashpot (elastic)", [](ContactLaw& l) { l.damping = DampingModel::None; }, nullptr, nullptr},
        {"viscoelastic", "Hertz dashpot gamma_n sqrt(d) v_n, gamma_n = viscous_damping sqrt(E* m*); friction springs' "
                         "dashpots spring_damping sqrt(k m*)",
         [](ContactLaw& l) { l.damping = DampingModel::Viscoelastic; }, nullptr, nullptr}}},
      {"tangential",
       {{"mindlin", "no-slip Mindlin spring kt = 8 G* a with Coulomb limit",
         [](ContactLaw& l) { l.tangential = tangential::Mindlin{}; }, "youngs_modulus", &Material::youngs_modulus},
        {"linear", "constant spring kt with Coulomb limit", [](ContactLaw& l) { l.tangential = tangential::Linear{}; },
         "normal_stiffness", &Material::normal_stiffness},
        {"none", "frictionless", [](ContactLaw& l) { l.tangential = tangential::None{}; }, nullptr, nullptr}}},
      {"rolling",
       {{"none", "no rolling resistance", [](ContactLaw& l) { l.rolling = rolling::None{}; }, nullptr, nullptr},
        {"epsd", "elastic-plastic rolling spring (type C), |M| <= mu_r R* |Fn + Fc|",
         [](ContactLaw& l) { l.rolling = rolling::Epsd{}; }, nullptr, nullptr},
        {"sds", "rolling spring-dashpot-slider (Luding), K = kt R*^2, |M| <= lever |Fn + Fc|",
         [](ContactLaw& l) { l.rolling = rolling::Sds{}; }, nullptr, nullptr}}},
      {"twisting",
       {{"none", "no twisting resistance", [](ContactLaw& l) { l.twisting = twisting::None{}; }, nullptr, nullptr},
        {"sds", "twisting spring-slider, |M| <= mu_t R* |Fn + Fc|", [](ContactLaw& l) { l.twisting = twisting::Sds{}; },
         nullptr, nullptr}}},
      {"cohesion",
       {{"none", "no cohesion", [](ContactLaw& l) { l.cohesion = cohesion::None{}; }, nullptr, nullptr},
        {"dmt", "DMT: constant pull-off force while touching", [](ContactLaw& l) { l.cohesion = cohesion::Dmt{}; },
         nullptr, nullptr}}},
      {"levelset",
       {{"equivalent_sphere", "level-set pairs reduced to one equivalent-sphere contact through the slots above",
         [](ContactLaw& l) { l.levelset.law = LevelSetLaw::EquivalentSphere; }, nullptr, nullptr},
        {"node_springs", "LS-DEM: a linear spring kn and a Coulomb-limited shear spring kt at every node of the master inside the other body",
         [](ContactLaw& l) { l.levelset.law = LevelSetLaw::NodeSprings; }, "normal_stiffness", &Material::normal_stiffness},
        {"node_volume", "springs kn A / (2 A_ref) at the nodes of both grains inside the other: force ~ kn / A_ref x overlap volume",
         [](ContactLaw& l) { l.levelset.law = LevelSetLaw::NodeVolume; }, "normal_stiffness", &Material::normal_stiffness}}},
  };
  return slots;
}

const Slot& slot(const std::string& key) {
  for (const Slot& s : registry())
    if (key == s.key) return s;
  throw std::out_of_range("no contact slot " + key);
}

std::vector<std::string> choice_names(const Slot& s) {
  std::vector<std::string> names;
  for (const SlotChoice& c : s.choices) names.emplace_back(c.name);
  return names;
}

std::string default_choice(const Slot& s, const ContactLaw& law) {
  if (std::string(s.key) == "tangential") return is<NormalModel, normal::Linear>(law.normal) ? "linear" : "mindlin";
  return s.choices.front().name;
}

const SlotChoice& find_choice(const Slot& s, const std::string& name) {
  for (const SlotChoice& c : s.choices)
    if (name == c.name) return c;
  throw std::out_of_range(name);
}

std::optional<std::pair<std::string, std::string>> incompatibility(const ContactLaw& law) {
  if (!is<TwistingModel, twisting::None>(law.twisting) && is<TangentialModel, tangential::None>(law.tangential))
    return std::make_pair(std::string("twisting"),
                          std::string("the twisting spring takes its stiffness from the tangential slot; set contact.tangential"));
  if (is<RollingModel, rolling::Sds>(law.rolling) && is<TangentialModel, tangential::None>(law.tangential))
    return std::make_pair(std::string("rolling"),
                          std::string("the \"sds\" rolling spring takes its stiffness from the tangential slot; set contact.tangential"));
  if (law.damping == DampingModel::Viscoelastic && !is<NormalModel, normal::Hertz>(law.normal))
    return std::make_pair(std::string("damping"),
                          std::string("\"viscoelastic\" is the dashpot of the Hertz law (gamma_n sqrt(overlap) v_n); "
                                      "with normal = \"linear\" use damping = \"restitution\""));
  if (law.levelset.nodes()) {
    const char* why = nullptr;
    if (!is<NormalModel, normal::Linear>(law.normal)) why = "normal = \"linear\" (kn per node)";
    else if (is<TangentialModel, tangential::Mindlin>(law.tangential)) why = "tangential = \"linear\" or \"none\" (kt per node)";
    else if (!is<RollingModel, rolling::None>(law.rolling)) why = "rolling = \"none\" (the nodes' moments resist rolling)";
    else if (!is<TwistingModel, twisting::None>(law.twisting)) why = "twisting = \"none\" (the nodes' moments resist twisting)";
    else if (!is<CohesionModel, cohesion::None>(law.cohesion)) why = "cohesion = \"none\"";
    if (why)
      return std::make_pair(std::string("levelset"), std::string("the node-based level-set laws need ") + why +
                                                         "; these slots still apply to sphere-sphere and sphere-wall contacts");
  }
  return std::nullopt;
}

std::vector<std::pair<std::string, std::string>> describe(const ContactLaw& law) {
  auto name = [](const auto& v) { return std::visit([](auto m) { return std::string(decltype(m)::kName); }, v); };
  auto number = [](double x) { std::ostringstream o; o.precision(17); o << x; return o.str(); };
  std::vector<std::pair<std::string, std::string>> options;  // (the keys that go with a choice)
  if (law.damping == DampingModel::Viscoelastic)
    options = {{"viscous_damping", number(law.viscoelastic.viscous)}, {"spring_damping", number(law.viscoelastic.spring)}};
  if (is<RollingModel, rolling::Sds>(law.rolling))
    options.emplace_back("rolling_limit", law.rolling_limit == RollingLimit::Friction ? "friction" : "contact_size");
  std::vector<std::pair<std::string, std::string>> slots = {{"normal", name(law.normal)},
          {"damping", law.damping == DampingModel::Restitution ? "restitution"
                      : law.damping == DampingModel::None      ? "none"
                                                               : "viscoelastic"},
          {"tangential", name(law.tangential)},
          {"rolling", name(law.rolling)},
          {"twisting", name(law.twisting)},
          {"cohesion", name(law.cohesion)},
          {"levelset", law.levelset.law == LevelSetLaw::EquivalentSphere ? "equivalent_sphere"
                       : law.levelset.law == LevelSetLaw::NodeSprings    ? "node_springs"
                                                                         : "node_volume"}};
  slots.insert(slots.end(), options.begin(), options.end());
  return slots;
}

}  // namespace grainlab::contact
