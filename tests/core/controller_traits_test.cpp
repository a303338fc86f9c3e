// The traits table and the Gains field tables (core/controllers/controller_traits.hpp,
// gain_vector.hpp): every kind's names, labels, gain names in their vector order, paper gains
// and factory, pinned to what the four switches and the hand-written arrays gave before, and
// to the shipped data/gains/paper/*.json.
#include "core/controllers/controller_traits.hpp"

#include <gtest/gtest.h>

#include "core/enums.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/controllers/any_controller.hpp"
#include "core/gain_set.hpp"

namespace quadtune {
namespace {

std::string str(std::string_view s) { return std::string(s); }

// The gain names as the hand-written arrays listed them before the field tables.
const std::vector<std::string>& expected_names(ControllerKind k) {
  static const std::vector<std::string> pc = {
      "kp_x", "kp_y", "kp_z", "kd_x", "kd_y", "kd_z", "ki_x", "ki_y", "ki_z",
      "lambda_phi", "lambda_theta", "lambda_psi", "k_phi", "k_theta", "k_psi"};
  static const std::vector<std::string> wc = {
      "kpx", "kix", "kdx", "kpy", "kiy", "kdy", "kpz", "kiz", "kdz",
      "kp_phi", "kd_phi", "kp_theta", "kd_theta", "kp_psi", "kd_psi"};
  static const std::vector<std::string> mc = {
      "kp_x", "kp_y", "kp_z", "ki_x", "ki_y", "ki_z", "kd_x", "kd_y", "kd_z",
      "kpo_phi", "kpo_theta", "kpo_psi", "kio_phi", "kio_theta", "kio_psi",
      "kdo_phi", "kdo_theta", "kdo_psi"};
  static const std::vector<std::string> sc = {
      "k3_x",   "k3_y",   "k3_z",   "k3_phi",   "k3_theta",   "k3_psi",
      "q_x",    "q_y",    "q_z",    "q_phi",    "q_theta",    "q_psi",
      "lbar_x", "lbar_y", "lbar_z", "lbar_phi", "lbar_theta", "lbar_psi",
      "abar_x", "abar_y", "abar_z", "abar_phi", "abar_theta", "abar_psi"};
  switch (k) {
    case ControllerKind::PC: return pc;
    case ControllerKind::WC: return wc;
    case ControllerKind::MC: return mc;
    case ControllerKind::SC: return sc;
  }
  throw std::logic_error("kind");
}

Eigen::VectorXd distinct_values(std::size_t n) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = 0.25 + static_cast<double>(i);
  return v;
}

Eigen::VectorXd gains_of(const AnyController& c) {
  return std::visit([](const auto& k) { return k.gains().to_vector(); }, c);
}

TEST(ControllerTraits, OneRowPerKindInEnumOrder) {
  const auto& all = all_controller_traits();
  ASSERT_EQ(all.size(), kAllControllerKinds.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].kind, kAllControllerKinds[i]);
    EXPECT_EQ(&controller_traits(kAllControllerKinds[i]), &all[i]);
  }
  EXPECT_THROW(controller_traits(static_cast<ControllerKind>(7)), std::invalid_argument);
}

TEST(ControllerTraits, NamesLabelsAndDescriptionsAsBefore) {
  const std::vector<std::string> names = {"pc", "wc", "mc", "sc"};
  const std::vector<std::string> labels = {"PC", "WC", "MC", "SC"};
  for (std::size_t i = 0; i < kAllControllerKinds.size(); ++i) {
    const ControllerKind k = kAllControllerKinds[i];
    const ControllerTraits& t = controller_traits(k);
    EXPECT_EQ(str(t.name), names[i]);
    EXPECT_EQ(str(t.label), labels[i]);
    EXPECT_EQ(controller_kind_name(k), t.name);
    EXPECT_EQ(controller_kind_label(k), t.label);
    EXPECT_EQ(controller_kind_description(k), t.description);
    // study.cpp hands label().data() to a printf-style logger.
    EXPECT_EQ(t.label.data()[t.label.size()], '\0');
    EXPECT_EQ(str(t.description).rfind(labels[i] + ": ", 0), 0u) << t.description;
    EXPECT_EQ(controller_kind_table().parse(t.name), k);
    EXPECT_EQ(controller_kind_table().parse(t.label), k);
  }
  EXPECT_EQ(str(controller_kind_description(ControllerKind::PC)),
            "PC: robust PID, model-based attitude loop (Miranda-Colorado & Aguilar 2019)");
  EXPECT_EQ(str(controller_kind_description(ControllerKind::SC)),
            "SC: sliding mode with a PID-like surface (Sumantri et al.)");
  EXPECT_EQ(controller_kind_name(static_cast<ControllerKind>(7)), "?");
  EXPECT_EQ(controller_kind_table().parse("Pc"), ControllerKind::PC);
  EXPECT_EQ(controller_kind_table().parse("p"), std::nullopt);
  EXPECT_EQ(controller_kind_table().parse("pcx"), std::nullopt);
  EXPECT_EQ(controller_kind_table().parse("xc"), std::nullopt);
}

TEST(ControllerTraits, GainNamesInTheirFormerOrderWithDocs) {
  for (ControllerKind k : kAllControllerKinds) {
    SCOPED_TRACE(str(controller_kind_name(k)));
    const ControllerTraits& t = controller_traits(k);
    EXPECT_EQ(std::vector<std::string>(t.gain_names.begin(), t.gain_names.end()),
              expected_names(k));
    EXPECT_EQ(gain_names(k), expected_names(k));
    ASSERT_EQ(t.gain_docs.size(), t.gain_names.size());
    for (std::string_view d : t.gain_docs) {
      EXPECT_FALSE(d.empty());
      EXPECT_NE(d.find('['), std::string_view::npos) << d << ": no unit";
    }
  }
}

TEST(ControllerTraits, NamesAndPaperGainsMatchTheShippedFiles) {
  for (ControllerKind k : kAllControllerKinds) {
    const std::string name = str(controller_kind_name(k));
    SCOPED_TRACE(name);
    const std::string file =
        std::string(QUADTUNE_SOURCE_DIR) + "/data/gains/paper/" + name + ".json";
    std::ifstream in(file);
    ASSERT_TRUE(in) << file;
    // ordered_json keeps the file's key order, which is the vector order.
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(in);
    EXPECT_EQ(j.at("controller").get<std::string>(), name);
    std::vector<std::string> keys;
    std::vector<double> values;
    for (const auto& [key, value] : j.at("gains").items()) {
      keys.push_back(key);
      values.push_back(value.get<double>());
    }
    EXPECT_EQ(keys, expected_names(k));
    const Eigen::VectorXd paper = controller_traits(k).paper_gains();
    ASSERT_EQ(static_cast<std::size_t>(paper.size()), values.size());
    for (std::size_t i = 0; i < values.size(); ++i)
      EXPECT_EQ(paper[static_cast<Eigen::Index>(i)], values[i]) << keys[i];
    EXPECT_EQ(paper_gains(k).values, paper);
  }
}

TEST(ControllerTraits, FactoryBuildsEachKindWithItsGains) {
  for (ControllerKind k : kAllControllerKinds) {
    SCOPED_TRACE(str(controller_kind_name(k)));
    const ControllerTraits& t = controller_traits(k);
    const Eigen::VectorXd v = distinct_values(t.gain_names.size());
    const AnyController a = t.make(v, ControllerContext{});
    EXPECT_EQ(kind_of(a), k);
    EXPECT_EQ(gains_of(a), v);
    const AnyController b = make_controller(k, v, ControllerContext{});
    EXPECT_EQ(kind_of(b), k);
    EXPECT_EQ(gains_of(b), v);
    const AnyController c = make_controller(make_gain_set(k, v), ControllerContext{});
    EXPECT_EQ(gains_of(c), v);
    EXPECT_EQ(kind_of(make_controller(paper_gains(k), ControllerContext{})), k);
    try {
      (void)t.make(Eigen::VectorXd::Ones(3), ControllerContext{});
      FAIL() << "no throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(str(e.what()), str(t.name) + " gains: expected " +
                                   std::to_string(t.gain_names.size()) + " values, got 3");
    }
  }
}

// The table-driven validate() reports the first bad gain in vector order, by its name.
TEST(GainTables, ValidateNamesTheFirstBadGainOfEveryField) {
  for (ControllerKind k : kAllControllerKinds) {
    const ControllerTraits& t = controller_traits(k);
    const std::size_t n = t.gain_names.size();
    for (std::size_t i = 0; i < n; ++i) {
      SCOPED_TRACE(str(t.name) + "." + str(t.gain_names[i]));
      Eigen::VectorXd v = distinct_values(n);
      v[static_cast<Eigen::Index>(i)] = -1.0;
      if (i + 1 < n) v[static_cast<Eigen::Index>(i + 1)] = std::nan("");
      try {
        (void)t.make(v, ControllerContext{});
        FAIL() << "no throw";
      } catch (const std::invalid_argument& e) {
        EXPECT_EQ(str(e.what()),
                  str(t.name) + "." + str(t.gain_names[i]) + " = -1: must be a finite number >= 0");
      }
    }
  }
  PcGains g;
  g.lambda[2] = INFINITY;
  EXPECT_EQ(g.validate(), "pc.lambda_psi = inf: must be a finite number >= 0");
  ScGains s;
  s.abar[4] = -0.5;
  EXPECT_EQ(s.validate(), "sc.abar_theta = -0.5: must be a finite number >= 0");
}

// Each vector entry lands in exactly one struct component, the one its name says.
TEST(GainTables, EachEntryMovesOnlyItsNamedComponent) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(WcGains::size);
  v[4] = 7.0;  // kiy
  WcGains wc = WcGains::from_vector(v);
  EXPECT_EQ(wc.ki, Vec3(0.0, 7.0, 0.0));
  const Vec3 others = wc.kp + wc.kd + wc.kp_att + wc.kd_att;
  EXPECT_EQ(others, Vec3::Zero());
  v.setZero();
  v[12] = 3.0;  // kd_theta
  wc = WcGains::from_vector(v);
  EXPECT_EQ(wc.kd_att, Vec3(0.0, 3.0, 0.0));

  for (ControllerKind k : kAllControllerKinds) {
    const ControllerTraits& t = controller_traits(k);
    const std::size_t n = t.gain_names.size();
    std::set<std::string_view> seen(t.gain_names.begin(), t.gain_names.end());
    EXPECT_EQ(seen.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
      e[static_cast<Eigen::Index>(i)] = 1.0;
      EXPECT_EQ(gains_of(t.make(e, ControllerContext{})), e) << t.gain_names[i];
    }
  }
}

}  // namespace
}  // namespace quadtune
