// Tire models: each checked against its seed equation at points where the answer is known by hand.

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>

#include "emulator/tires/dugoff_tire.hpp"
#include "emulator/tires/magic_formula_tire.hpp"
#include "emulator/tires/saturating_tire.hpp"
#include "emulator/tires/tir_file.hpp"
#include "emulator/tires/tire_registry.hpp"

namespace hilemu::emulator {
namespace {

TireParameters stiff_tire() {
  TireParameters p;
  p.cornering_stiffness_front = 60000.0;
  p.cornering_stiffness_rear = 70000.0;
  p.longitudinal_stiffness_front = 80000.0;
  p.longitudinal_stiffness_rear = 90000.0;
  return p;
}

TEST(DugoffTire, SmallSlipIsLinearWithTheSeedOnePlusSigmaFactor) {
  // seed 000 eqs. (18)-(19) with f(lambda) = 1: Fx = C_s*s/(1+s), Fy = C_a*tan(a)/(1+s)
  const DugoffTire tire{stiff_tire()};
  const TireForces f = tire.forces(TireInput::from_slip(0.01, 0.005, 4000.0, 1.0), Axle::front);
  EXPECT_DOUBLE_EQ(f.longitudinal, 80000.0 * 0.01 / 1.01);
  EXPECT_DOUBLE_EQ(f.lateral, 60000.0 * 0.005 / 1.01);
  const TireForces rear = tire.forces(TireInput::from_slip(0.0, 0.005, 4000.0, 1.0), Axle::rear);
  EXPECT_DOUBLE_EQ(rear.lateral, 70000.0 * 0.005);
}

TEST(DugoffTire, FullSlidingApproachesTheFrictionLimitAndNeverExceedsIt) {
  const DugoffTire tire{stiff_tire()};
  for (double slip : {-1.0, -0.5, 0.3, 2.0, 20.0}) {
    for (double tangent : {0.0, 0.2, -0.8, 3.0}) {
      const TireForces f = tire.forces(TireInput::from_slip(slip, tangent, 5000.0, 0.8), Axle::front);
      EXPECT_LE(std::hypot(f.longitudinal, f.lateral), 0.8 * 5000.0 * (1.0 + 1e-12)) << slip << " " << tangent;
    }
  }
  // Locked wheel (s = -1): lambda = 0, f = 0 * ... the resultant is mu*Fz along the slip direction.
  const TireForces locked = tire.forces(TireInput::from_slip(-1.0, 0.0, 5000.0, 0.8), Axle::front);
  EXPECT_NEAR(locked.longitudinal, -0.8 * 5000.0, 1e-9);
}

TEST(DugoffTire, CombinedSlipReducesLateralForce) {
  const DugoffTire tire{stiff_tire()};
  const double pure = tire.forces(TireInput::from_slip(0.0, 0.1, 4000.0, 1.0), Axle::front).lateral;
  const double braking = tire.forces(TireInput::from_slip(-0.2, 0.1, 4000.0, 1.0), Axle::front).lateral;
  EXPECT_LT(braking, 0.6 * pure);
}

TEST(DugoffTire, LiftedWheelMakesNoForce) {
  const DugoffTire tire{stiff_tire()};
  const TireForces f = tire.forces(TireInput::from_slip(0.3, 0.2, 0.0, 1.0), Axle::rear);
  EXPECT_EQ(f.longitudinal, 0.0);
  EXPECT_EQ(f.lateral, 0.0);
}

TEST(TireModels, LateralForceIsExactlyOddInSlipAngleForMirrorSymmetry) {
  const TireParameters parameters = stiff_tire();
  const DugoffTire dugoff{parameters};
  const SaturatingTire saturating{parameters};
  const MagicFormulaTire magic{parameters};
  for (double tangent : {1e-4, 0.03, 0.2, 1.5}) {
    for (double slip : {0.0, -0.1, 0.05}) {
      const TireInput left = TireInput::from_slip(slip, tangent, 3500.0, 0.9);
      const TireInput right = TireInput::from_slip(slip, -tangent, 3500.0, 0.9);
      EXPECT_EQ(dugoff.forces(left, Axle::front).lateral, -dugoff.forces(right, Axle::front).lateral);
      EXPECT_EQ(saturating.forces(left, Axle::front).lateral, -saturating.forces(right, Axle::front).lateral);
      EXPECT_EQ(magic.forces(left, Axle::front).lateral, -magic.forces(right, Axle::front).lateral);
      EXPECT_EQ(magic.forces(left, Axle::front).longitudinal, magic.forces(right, Axle::front).longitudinal);
    }
  }
}

TEST(SaturatingTire, MatchesSeed001Equation25AndSaturatesAtMuFz) {
  // seed 001 eq. (2.5): F = C*a / (1 + C*|a|/(mu*Fz))
  const SaturatingTire tire{stiff_tire()};
  const double c = 60000.0, alpha = 0.05, mu_fz = 0.9 * 4000.0;
  EXPECT_NEAR(tire.forces(TireInput::from_slip(0.0, alpha, 4000.0, 0.9), Axle::front).lateral,
              c * alpha / (1.0 + c * alpha / mu_fz), 1e-9);
  EXPECT_NEAR(tire.forces(TireInput::from_slip(0.0, -alpha, 4000.0, 0.9), Axle::front).lateral,
              -c * alpha / (1.0 + c * alpha / mu_fz), 1e-9);
  EXPECT_LT(tire.forces(TireInput::from_slip(0.0, 100.0, 4000.0, 0.9), Axle::front).lateral, mu_fz);
  EXPECT_GT(tire.forces(TireInput::from_slip(0.0, 100.0, 4000.0, 0.9), Axle::front).lateral, 0.99 * mu_fz);
}

TEST(MagicFormulaTire, DryTarmacPeakIsDFzAndSlopeIsBCDFz) {
  const MagicFormulaTire tire{TireParameters{}};
  double peak = 0.0;
  for (double slip = 0.0; slip < 0.5; slip += 0.001) {
    peak = std::max(peak, tire.forces(TireInput::from_slip(slip, 0.0, 4000.0, 1.0), Axle::front).longitudinal);
  }
  EXPECT_NEAR(peak, 1.0 * 4000.0, 4000.0 * 1e-3);  // D = 1 on dry tarmac (seed 002 Table 2.2)
  const double small = 1e-6;
  EXPECT_NEAR(tire.forces(TireInput::from_slip(0.0, small, 4000.0, 1.0), Axle::front).lateral / small,
              10.0 * 1.9 * 1.0 * 4000.0, 1.0);
  EXPECT_DOUBLE_EQ(tire.cornering_stiffness(Axle::front, 4000.0), 10.0 * 1.9 * 1.0 * 4000.0);
}

TEST(MagicFormulaTire, RoadFrictionSelectsTheSeedRoadConditionRows) {
  const MagicFormulaTire tire{TireParameters{}};
  const MagicFormulaCoefficients wet = tire.coefficients(0.82);
  EXPECT_DOUBLE_EQ(wet.stiffness_factor, 12.0);
  EXPECT_DOUBLE_EQ(wet.shape_factor, 2.3);
  const MagicFormulaCoefficients ice = tire.coefficients(0.1);
  EXPECT_DOUBLE_EQ(ice.stiffness_factor, 4.0);
  const MagicFormulaCoefficients between = tire.coefficients(0.2);  // halfway between ice and snow
  EXPECT_DOUBLE_EQ(between.stiffness_factor, 4.5);
  EXPECT_DOUBLE_EQ(between.peak_factor, 0.2);
}

TEST(MagicFormulaTire, FrictionCircleLimitsLateralForceWhenBraking) {
  // seed 002 eq. (2.28): Fy <= sqrt((mu*Fz)^2 - Fx^2)
  const MagicFormulaTire tire{TireParameters{}};
  const TireForces f = tire.forces(TireInput::from_slip(-0.1, 0.2, 4000.0, 1.0), Axle::front);
  EXPECT_LE(f.lateral * f.lateral + f.longitudinal * f.longitudinal, 4000.0 * 4000.0 * (1.0 + 1e-12));
  EXPECT_LT(f.lateral, tire.forces(TireInput::from_slip(0.0, 0.2, 4000.0, 1.0), Axle::front).lateral);
}

// The carcass model (docs/model.md section 4) reads the static friction at the peak slip and shortens
// the relaxation length by the secant ratio |C*slip|/|F|; both come from the tire models (the ratio as
// the reference speed times it: with a reference speed of 1 m/s, the ratio itself).
TEST(MagicFormulaTire, PeakSlipIsWhereTheForceStopsRising) {
  const MagicFormulaTire tire{TireParameters{}};
  const double peak = tire.peak_slip();
  EXPECT_NEAR(peak, 0.181, 0.001);  // B x = 1.81 for seed 002's dry row
  auto force = [&](double slip) {
    return tire.forces(TireInput::from_slip(slip, 0.0, 4000.0, 1.0), Axle::front).longitudinal;
  };
  EXPECT_NEAR(force(peak), 4000.0, 1e-6);
  EXPECT_GT(force(peak), force(0.98 * peak));
  EXPECT_GT(force(peak), force(1.02 * peak));
  EXPECT_TRUE(std::isinf(DugoffTire{stiff_tire()}.peak_slip())) << "Dugoff never falls past a peak";
  EXPECT_TRUE(std::isinf(SaturatingTire{stiff_tire()}.peak_slip()));
}

TEST(TireModels, SecantRatioIsOneAtTheOriginAndGrowsAsTheTireSlides) {
  const TireParameters parameters = stiff_tire();
  const DugoffTire dugoff{parameters};
  const SaturatingTire saturating{parameters};
  const MagicFormulaTire magic{parameters};
  for (const TireModel* model : std::initializer_list<const TireModel*>{&dugoff, &saturating, &magic}) {
    const TireForces origin = model->forces(TireInput::from_slip(0.0, 0.0, 4000.0, 1.0), Axle::front);
    EXPECT_DOUBLE_EQ(origin.longitudinal_relaxation_speed, 1.0) << model->name();
    EXPECT_DOUBLE_EQ(origin.lateral_relaxation_speed, 1.0) << model->name();
    const double stiffness = model->longitudinal_stiffness(Axle::front, 4000.0);
    for (double slip : {0.001, 0.05, 0.3, -1.0}) {
      const TireForces f = model->forces(TireInput::from_slip(slip, 0.0, 4000.0, 1.0), Axle::front);
      EXPECT_NEAR(f.longitudinal_relaxation_speed, std::abs(stiffness * slip) / std::abs(f.longitudinal),
                  1e-9 * f.longitudinal_relaxation_speed)
          << model->name() << " slip " << slip;
    }
    EXPECT_GT(model->forces(TireInput::from_slip(-1.0, 0.0, 4000.0, 1.0), Axle::front).longitudinal_relaxation_speed,
              5.0)
        << model->name();
    EXPECT_GE(model->forces(TireInput::from_slip(0.3, 0.0, 0.0, 1.0), Axle::front).longitudinal_relaxation_speed,
              no_force_relaxation_speed)
        << model->name() << ": a lifted wheel holds no deflection";
  }
}

// The models take the slip as velocities over a reference speed: the same slip formed at 0.3 m/s or
// at 30 m/s gives the same force, and the relaxation speed scales with the reference speed.
TEST(TireModels, ForcesDependOnTheSlipNotOnTheSpeedItIsFormedAt) {
  const TireParameters parameters = stiff_tire();
  const DugoffTire dugoff{parameters};
  const SaturatingTire saturating{parameters};
  const MagicFormulaTire magic{parameters};
  for (const TireModel* model : std::initializer_list<const TireModel*>{&dugoff, &saturating, &magic}) {
    for (double slip : {0.01, -0.3, -1.0}) {
      const TireForces unit = model->forces(TireInput::from_slip(slip, 0.05, 4000.0, 0.9), Axle::rear);
      for (double speed : {0.3, 30.0}) {
        const TireForces f = model->forces({slip * speed, 0.05 * speed, speed, 4000.0, 0.9}, Axle::rear);
        EXPECT_NEAR(f.longitudinal, unit.longitudinal, 1e-9 * std::abs(unit.longitudinal)) << model->name();
        EXPECT_NEAR(f.lateral, unit.lateral, 1e-9 * std::abs(unit.lateral)) << model->name();
        EXPECT_NEAR(f.lateral_relaxation_speed, speed * unit.lateral_relaxation_speed,
                    1e-9 * speed * unit.lateral_relaxation_speed)
            << model->name();
      }
    }
  }
}

// The registry is the only list of tire models: each name a preset may give resolves to its kind,
// builds the model of that name through both factories, and maps back to the same name.
TEST(TireRegistry, EveryRegisteredNameBuildsThatModelThroughBothFactoriesAndMapsBack) {
  ASSERT_EQ(tire_model_names().size(), std::variant_size_v<TireModelVariant>);
  for (std::string_view name : tire_model_names()) {
    const std::optional<TireModelKind> kind = find_tire_model(name);
    ASSERT_TRUE(kind.has_value()) << name;
    EXPECT_EQ(tire_model_name(*kind), name);
    TireParameters parameters = stiff_tire();
    parameters.model = *kind;
    // Magic Formula 5.2/6.1 takes its coefficients from a .tir file (the shipped one here).
    parameters.tir = std::make_shared<const MagicFormulaCoefficientSet>(
        read_tir_file(std::string{HILEMU_SOURCE_DIR} + "/emulator/tires/data/volvo_s90_245_45r18.tir").coefficients);
    EXPECT_EQ(make_tire_model(parameters)->name(), name);
    EXPECT_EQ(std::visit([](const auto& model) { return model.name(); }, make_tire(parameters)), name);
  }
  EXPECT_EQ(tire_model_choices(), "dugoff, magic_formula, saturating or magic_formula_6");
}

TEST(TireRegistry, AnUnregisteredNameIsNotFound) {
  EXPECT_FALSE(find_tire_model("dugof").has_value());
  EXPECT_FALSE(find_tire_model("").has_value());
}

}  // namespace
}  // namespace hilemu::emulator
