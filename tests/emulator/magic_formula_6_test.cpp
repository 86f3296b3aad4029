// Magic Formula 6.1 with the shipped volvo_s90 coefficients, against values computed independently of
// this code by the short Python below (the equations of Pacejka 2012, eqs. 4.E9-4.E67, written out for
// this file's non-zero coefficients only):
//
//   from math import *
//   Fz0 = 5000.0
//   def fx0(k, Fz):
//       dfz = (Fz-Fz0)/Fz0; C = 1.6; D = (1.0-0.06*dfz)*Fz; E = -0.5
//       K = Fz*20*exp(-0.2*dfz); B = K/(C*D+1e-6)
//       return D*sin(C*atan(B*k-E*(B*k-atan(B*k))))
//   def fy0(a, Fz):
//       dfz = (Fz-Fz0)/Fz0; C = 1.3; D = (0.95-0.08*dfz)*Fz; E = -0.9
//       K = -19.9*Fz0*sin(2*atan(Fz/(1.5*Fz0))); B = K/(C*D+1e-6)
//       return D*sin(C*atan(B*a-E*(B*a-atan(B*a))))
//   def comb(k, a, Fz):
//       Gxa = cos(atan(12*cos(atan(10*k))*a)); Gyk = cos(atan(10*cos(atan(10*a))*k))
//       return Gxa*fx0(k, Fz), Gyk*fy0(a, Fz)

#include "emulator/tires/magic_formula_6_tire.hpp"
#include "emulator/tires/tire_carcass.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <utility>

namespace hilemu::emulator {
namespace {

const MagicFormulaCoefficientSet& shipped() {
  static const MagicFormulaCoefficientSet coefficients =
      read_tir_file(std::string{HILEMU_SOURCE_DIR} + "/emulator/tires/data/volvo_s90_245_45r18.tir").coefficients;
  return coefficients;
}

TireParameters shipped_tire() {
  TireParameters parameters;
  parameters.model = TireModelKind::magic_formula_6;
  parameters.tir = std::make_shared<const MagicFormulaCoefficientSet>(shipped());
  return parameters;
}

constexpr double loads[] = {3000.0, 5000.0, 7000.0};
constexpr double tolerance = 1e-9;  // relative

void expect_close(double actual, double expected, const char* what, double load) {
  EXPECT_NEAR(actual, expected, tolerance * std::abs(expected)) << what << " at Fz " << load;
}

TEST(MagicFormula6, PureLongitudinalForceAtThreeLoadsMatchesTheHandComputedFormula) {
  const MagicFormula6 formula{shipped()};
  const double driving[] = {2545.829097, 4012.248996, 5299.140901};   // fx0(0.05, Fz)
  const double braking[] = {-2457.64235, -4055.453264, -5618.87496};  // fx0(-0.3, Fz)
  for (int i = 0; i < 3; ++i) {
    expect_close(formula.evaluate(0.05, 0.0, 0.0, loads[i], 1.0).longitudinal_pure, driving[i], "Fx0(0.05)", loads[i]);
    expect_close(formula.evaluate(-0.3, 0.0, 0.0, loads[i], 1.0).longitudinal_pure, braking[i], "Fx0(-0.3)", loads[i]);
    EXPECT_EQ(formula.evaluate(0.05, 0.0, 0.0, loads[i], 1.0).longitudinal,
              formula.evaluate(0.05, 0.0, 0.0, loads[i], 1.0).longitudinal_pure)
        << "no slip angle: the weight Gxa is 1";
  }
}

TEST(MagicFormula6, PureLateralForceAtThreeLoadsMatchesTheHandComputedFormula) {
  const MagicFormula6 formula{shipped()};
  const double small[] = {-2554.586888, -3739.499801, -4361.138391};  // fy0(0.05, Fz), ISO sign
  const double large[] = {2859.371122, 4665.587807, 6390.277483};     // fy0(-0.2, Fz)
  for (int i = 0; i < 3; ++i) {
    expect_close(formula.evaluate(0.0, 0.05, 0.0, loads[i], 1.0).lateral_pure, small[i], "Fy0(0.05)", loads[i]);
    expect_close(formula.evaluate(0.0, -0.2, 0.0, loads[i], 1.0).lateral_pure, large[i], "Fy0(-0.2)", loads[i]);
  }
}

TEST(MagicFormula6, CombinedSlipWeightsAtThreeLoadsMatchTheHandComputedFormula) {
  const MagicFormula6 formula{shipped()};
  const double longitudinal[] = {2633.424977, 4240.858376, 5718.689516};  // comb(0.08, 0.06, Fz)
  const double lateral[] = {-2256.379887, -3390.654941, -4066.951777};
  for (int i = 0; i < 3; ++i) {
    const MagicFormulaSlipForces f = formula.evaluate(0.08, 0.06, 0.0, loads[i], 1.0);
    expect_close(f.longitudinal, longitudinal[i], "Fx(0.08, 0.06)", loads[i]);
    expect_close(f.lateral, lateral[i], "Fy(0.08, 0.06)", loads[i]);
    EXPECT_LT(std::abs(f.longitudinal), std::abs(f.longitudinal_pure)) << "a slip angle costs traction";
    EXPECT_LT(std::abs(f.lateral), std::abs(f.lateral_pure)) << "traction costs side force";
  }
}

// The load sensitivity that makes load transfer cost grip: per newton of load, cornering stiffness and
// friction fall as the load rises (PKY2, PDY2 < 0), so two wheels sharing an axle's load unequally
// give less than two equal ones.
TEST(MagicFormula6, CorneringStiffnessAndFrictionPerLoadFallWithLoad) {
  const MagicFormula6Tire tire{shipped_tire()};
  double previous_stiffness = 1e9, previous_friction = 1e9;
  for (double load : loads) {
    const double stiffness = tire.cornering_stiffness(Axle::front, load) / load;
    const double friction = tire.formula().evaluate(0.0, 0.1, 0.0, load, 1.0).lateral_friction;
    EXPECT_LT(stiffness, previous_stiffness) << load;
    EXPECT_LT(friction, previous_friction) << load;
    previous_stiffness = stiffness;
    previous_friction = friction;
  }
  const double transfer = 1500.0, load = 5000.0;
  EXPECT_LT(
      tire.cornering_stiffness(Axle::front, load - transfer) + tire.cornering_stiffness(Axle::front, load + transfer),
      2.0 * tire.cornering_stiffness(Axle::front, load));
  // Kya = 19.9 * 5000 * sin(2 atan(1/1.5)) N/rad at the nominal load (the derivation in docs/model.md)
  EXPECT_NEAR(tire.cornering_stiffness(Axle::front, 5000.0), 19.9 * 5000.0 * std::sin(2.0 * std::atan(1.0 / 1.5)),
              1e-6);
  EXPECT_NEAR(tire.longitudinal_stiffness(Axle::rear, 5000.0), 20.0 * 5000.0, 1e-6);
}

// The model's sign convention (positive tan(alpha) pushes left) is the file's ISO one mirrored; the
// tire is symmetric, so opposite slips give exactly opposite forces.
TEST(MagicFormula6, TheTireModelTurnsIsoSignsIntoTheModelsAndIsMirrorSymmetric) {
  const MagicFormula6Tire tire{shipped_tire()};
  const TireForces left = tire.forces(TireInput::from_slip(0.0, 0.05, 5000.0, 1.0), Axle::front);
  expect_close(left.lateral, 3739.499801, "Fy(tan alpha = 0.05)", 5000.0);
  const TireForces right = tire.forces(TireInput::from_slip(0.0, -0.05, 5000.0, 1.0), Axle::front);
  EXPECT_EQ(right.lateral, -left.lateral);
  const TireForces a = tire.forces(TireInput::from_slip(0.1, 0.07, 4000.0, 1.0), Axle::rear);
  const TireForces b = tire.forces(TireInput::from_slip(0.1, -0.07, 4000.0, 1.0), Axle::rear);
  EXPECT_EQ(a.longitudinal, b.longitudinal);
  EXPECT_EQ(a.lateral, -b.lateral);
  EXPECT_GE(a.lateral_relaxation_speed, 1.0) << "never slower than the linear range";
}

// A measured file is not symmetric: conicity and ply steer shift the curve (PHY1, PVY1), and the file
// describes the tire on one side of the car (TYRESIDE). The other side's wheels carry its mirror image,
// -Fy(-alpha), as MF-Tyre mounts them: at zero slip the two tires of an axle push against each other
// with exactly opposite forces instead of both pushing the car sideways.
TEST(MagicFormula6, TheWheelsOfTheOtherSideCarryTheMirrorImageOfTheFilesTire) {
  MagicFormulaCoefficientSet measured = shipped();
  measured.PHY1 = 0.004;
  measured.PVY1 = 0.03;
  for (const TireSide side : {TireSide::left, TireSide::right}) {
    measured.side = side;
    TireParameters parameters = shipped_tire();
    parameters.tir = std::make_shared<const MagicFormulaCoefficientSet>(measured);
    const MagicFormula6Tire tire{parameters};
    const std::size_t described = side == TireSide::left ? wheel::front_left : wheel::front_right;
    const std::size_t mirrored = side == TireSide::left ? wheel::front_right : wheel::front_left;
    const TireInput straight = TireInput::from_slip(0.0, 0.0, 5000.0, 1.0);
    const double shift = tire.evaluate_on_wheel(straight, described).lateral;
    EXPECT_GT(std::abs(shift), 50.0) << "PVY1 = 0.03 pushes at zero slip";
    EXPECT_EQ(tire.evaluate_on_wheel(straight, described).lateral, tire.forces(straight, Axle::front).lateral)
        << "the described side is the file's tire";
    EXPECT_EQ(tire.evaluate_on_wheel(straight, mirrored).lateral, -shift) << "the axle's two shifts cancel";
    for (const double slip : {0.03, -0.08}) {
      const TireInput input = TireInput::from_slip(0.05, slip, 4500.0, 1.0);
      const TireInput opposite = TireInput::from_slip(0.05, -slip, 4500.0, 1.0);
      const TireForces on_mirrored = tire.evaluate_on_wheel(input, mirrored);
      const TireForces file = tire.forces(opposite, Axle::front);
      EXPECT_EQ(on_mirrored.lateral, -file.lateral) << slip;
      EXPECT_EQ(on_mirrored.longitudinal, file.longitudinal) << slip;
      EXPECT_NE(on_mirrored.lateral, tire.forces(input, Axle::front).lateral) << "asymmetric: mirroring matters";
    }
    const PerWheel<TireForces> four = tire.forces(PerWheel<TireInput>{straight, straight, straight, straight});
    EXPECT_EQ(four[wheel::front_left].lateral + four[wheel::front_right].lateral, 0.0);
    EXPECT_EQ(four[wheel::rear_left].lateral + four[wheel::rear_right].lateral, 0.0);
  }
}

// Road friction multiplies LMUX/LMUY: on mu = 0.4 the force peaks at 0.4 of the dry peak; a lifted
// wheel or a road without friction gives nothing.
TEST(MagicFormula6, RoadFrictionScalesThePeakAndNoLoadGivesNoForce) {
  const MagicFormula6Tire tire{shipped_tire()};
  auto peak = [&](double mu) {
    double best = 0.0;
    for (int i = 1; i <= 2000; ++i) {
      best = std::max(best, tire.forces(TireInput::from_slip(i * 0.0005, 0.0, 5000.0, mu), Axle::front).longitudinal);
    }
    return best;
  };
  EXPECT_NEAR(peak(1.0), 5000.0, 1.0) << "PDX1 = 1 at FNOMIN";
  EXPECT_NEAR(peak(0.4), 0.4 * peak(1.0), 1.0);
  EXPECT_EQ(tire.forces(TireInput::from_slip(0.1, 0.1, 0.0, 1.0), Axle::front).longitudinal, 0.0);
  EXPECT_EQ(tire.forces(TireInput::from_slip(0.1, 0.1, 5000.0, 0.0), Axle::front).lateral, 0.0);
  EXPECT_GT(tire.peak_slip(), 0.05);
  EXPECT_LT(tire.peak_slip(), 0.2);
}

// The carcass clips at the tire's own peak, not at mu Fz: at 3000 N (dfz = -0.4) PDX2 = -0.06 gives
// mu_x = 1.024, so a lightly loaded tire transmits 2.4 % more than the road's nominal mu = 1 would allow
// (clipping at mu Fz cut the MF's own peak). Above FNOMIN mu_x, mu_y < 1: the peak is below mu Fz.
TEST(MagicFormula6, TheForceLimitIsTheTiresOwnPeakAboveMuFzAtLightLoad) {
  const MagicFormula6Tire tire{shipped_tire()};
  const TireInput light = TireInput::from_slip(0.0, 0.0, 3000.0, 1.0);
  const MagicFormulaSlipForces f = tire.formula().evaluate(0.0, 0.0, 0.0, 3000.0, 1.0);
  EXPECT_DOUBLE_EQ(tire.force_limit(light, {}), std::max(f.longitudinal_friction, f.lateral_friction) * 3000.0);
  EXPECT_NEAR(tire.force_limit(light, {}), 1.024 * 3000.0, 1e-6);
  EXPECT_GT(tire.force_limit(light, {}), light.friction * light.vertical_force);
  // The largest longitudinal force over the slip range is that limit.
  double best = 0.0;
  for (int i = 1; i <= 4000; ++i) {
    best = std::max(best, tire.forces(TireInput::from_slip(i * 0.0001, 0.0, 3000.0, 1.0), Axle::front).longitudinal);
  }
  EXPECT_NEAR(best, tire.force_limit(light, {}), 0.5);
  EXPECT_LT(tire.force_limit(TireInput::from_slip(0.0, 0.0, 7000.0, 0.5), {}), 0.5 * 7000.0);
  EXPECT_EQ(tire.force_limit(TireInput::from_slip(0.0, 0.0, 0.0, 1.0), {}), 0.0) << "a lifted wheel";
  EXPECT_EQ(tire.force_limit(TireInput::from_slip(0.0, 0.0, 5000.0, 0.0), {}), 0.0) << "no friction";
}

// The aligning coefficients both hand computations below set: every term the shipped file leaves at 0
// (load, camber, combined slip, residual torque, moment arm) and a slip-ratio-induced side force SVyk.
MagicFormulaCoefficientSet aligning_test_coefficients() {
  MagicFormulaCoefficientSet c = shipped();
  c.QBZ1 = 10, c.QBZ2 = -1.0, c.QBZ3 = 0.4, c.QBZ5 = -0.3, c.QBZ6 = 0.5, c.QBZ9 = 2.0, c.QBZ10 = 0.4;
  c.QCZ1 = 1.1, c.QDZ1 = 0.12, c.QDZ2 = -0.01, c.QDZ3 = 0.5, c.QDZ4 = 2.0, c.QDZ6 = 0.003, c.QDZ7 = -0.002;
  c.QDZ8 = -0.08, c.QDZ9 = 0.01, c.QDZ10 = 0.05, c.QDZ11 = -0.02;
  c.QEZ1 = -1.5, c.QEZ2 = 0.5, c.QEZ3 = -0.2, c.QEZ4 = 0.3, c.QEZ5 = 1.5;
  c.QHZ1 = 0.002, c.QHZ2 = -0.001, c.QHZ3 = 0.08, c.QHZ4 = 0.02;
  c.SSZ1 = 0.03, c.SSZ2 = 0.02, c.SSZ3 = 0.4, c.SSZ4 = -0.1;
  c.RVY1 = 0.02, c.RVY2 = 0.01, c.RVY3 = -0.1, c.RVY4 = 5.0, c.RVY5 = 1.9, c.RVY6 = 10.0;  // SVyk: not at the trail
  return c;
}

struct AligningCase {
  double kappa, alpha, gamma, load, moment, trail, residual, arm, trail_lateral;
};

// Each part of the moment against the hand computation, and the forces those of evaluate().
void expect_aligning(const MagicFormula6& formula, std::span<const AligningCase> cases, const char* trail_lateral) {
  for (const AligningCase& k : cases) {
    MagicFormulaSlipForces forces;
    const MagicFormulaAligning a = formula.aligning(k.kappa, k.alpha, k.gamma, k.load, 1.0, forces);
    expect_close(a.aligning_moment, k.moment, "Mz", k.load);
    expect_close(a.pneumatic_trail, k.trail, "t", k.load);
    expect_close(a.residual_torque, k.residual, "Mzr", k.load);
    expect_close(a.moment_arm, k.arm, "s", k.load);
    expect_close(a.trail_lateral, k.trail_lateral, trail_lateral, k.load);
    const MagicFormulaSlipForces plain = formula.evaluate(k.kappa, k.alpha, k.gamma, k.load, 1.0);
    EXPECT_EQ(forces.lateral, plain.lateral);
    EXPECT_EQ(forces.longitudinal, plain.longitudinal);
  }
}

// The aligning moment, MF 6.1 (eqs. 4.E31-4.E49 and combined 4.E71-4.E78, turn slip off), against the
// Python below, written from the equations independently of this code: the shipped file's forces with
// aligning coefficients that exercise every term the shipped file leaves at 0 (load, camber, combined
// slip, residual torque, moment arm) and a slip-ratio-induced side force SVyk (which acts at no trail),
// at three loads, three slip / camber points:
//   from math import *
//   Fz0 = 5000.0; R0 = 0.3513
//   (QBZ1 ... SSZ4, RVY1 ... RVY6: the values set in the test, as globals; R0 = UNLOADED_RADIUS,
//   mu = 1, dpi = 0)
//   def mf(k, a, g, Fz):
//       dfz = (Fz - Fz0) / Fz0; gs = sin(g)
//       Cx = 1.6; Dx = (1.0 - 0.06 * dfz) * Fz; Ex = -0.5; Kx = Fz * 20 * exp(-0.2 * dfz); Bx = Kx / (Cx * Dx + 1e-6)
//       Fx0 = Dx * sin(Cx * atan(Bx * k - Ex * (Bx * k - atan(Bx * k))))
//       Cy = 1.3; muy = (0.95 - 0.08 * dfz) * (1 - 0.5 * gs ** 2); Dy = muy * Fz
//       Kya = -19.9 * Fz0 * sin(2 * atan(Fz / (1.5 * Fz0))); Kyap = Kya + copysign(1e-6, Kya)
//       SVy = Fz * (-0.15) * gs
//       SHy = (Fz * (-0.9) * gs - SVy) / Kyap
//       ay = a + SHy; Ey = -0.9; By = Kya / (Cy * Dy + 1e-6)
//       Fy0 = Dy * sin(Cy * atan(By * ay - Ey * (By * ay - atan(By * ay)))) + SVy
//       Gxa = cos(atan(12 * cos(atan(10 * k)) * a)); Gyk = cos(atan(10 * cos(atan(10 * a)) * k))
//       SVyk = muy * Fz * (RVY1 + RVY2 * dfz + RVY3 * gs) * cos(atan(RVY4 * a)) * sin(RVY5 * atan(RVY6 * k))
//       return dict(Fx=Gxa * Fx0, Fy=Gyk * Fy0 + SVyk, Fy_trail=Gyk * Fy0, Kx=Kx, Kyap=Kyap,
//                   SHy=SHy, SVy=SVy, By=By, Cy=Cy, dfz=dfz, gs=gs)
//   def mz(k, a, g, Fz):
//       f = mf(k, a, g, Fz); f0 = mf(k, a, 0.0, Fz); dfz = f['dfz']; gs = f['gs']
//       at = a + QHZ1 + QHZ2 * dfz + (QHZ3 + QHZ4 * dfz) * gs
//       ar = a + f['SHy'] + f['SVy'] / f['Kyap']
//       Bt = (QBZ1 + QBZ2 * dfz + QBZ3 * dfz ** 2) * (1 + QBZ5 * abs(gs) + QBZ6 * gs ** 2)
//       Ct = QCZ1
//       Dt = Fz * (R0 / Fz0) * (QDZ1 + QDZ2 * dfz) * (1 + QDZ3 * abs(gs) + QDZ4 * gs ** 2)
//       Et = min(1, (QEZ1 + QEZ2 * dfz + QEZ3 * dfz ** 2) * (1 + (QEZ4 + QEZ5 * gs) * (2 / pi) * atan(Bt * Ct * at)))
//       Br = QBZ9 + QBZ10 * f['By'] * f['Cy']
//       cosa = 1 / sqrt(1 + a * a)
//       Dr = Fz * R0 * ((QDZ6 + QDZ7 * dfz) + ((QDZ8 + QDZ9 * dfz) + (QDZ10 + QDZ11 * dfz) * abs(gs)) * gs) * cosa
//       w = f['Kx'] / f['Kyap'] * k
//       ate = copysign(sqrt(at ** 2 + w ** 2), at); are = copysign(sqrt(ar ** 2 + w ** 2), ar)
//       t = Dt * cos(Ct * atan(Bt * ate - Et * (Bt * ate - atan(Bt * ate)))) * cosa
//       Mzr = Dr * cos(atan(Br * are))
//       s = R0 * (SSZ1 + SSZ2 * (f['Fy'] / Fz0) + (SSZ3 + SSZ4 * dfz) * gs)
//       return -t * f0['Fy_trail'] + Mzr + s * f['Fx'], t, Mzr, s, f0['Fy_trail']
TEST(MagicFormula6, AligningMomentAtThreeLoadsMatchesTheHandComputedFormula) {
  const MagicFormula6 formula{aligning_test_coefficients()};
  const AligningCase cases[] = {
      {0.0, 0.05, 0.0, 3000.0, 57.8568606493205, 0.0211778033764631, 3.75632183704303, 0.00694929450563779,
       -2554.5868875336},
      {0.0, 0.05, 0.0, 5000.0, 136.438172048819, 0.0351327977613699, 5.05908180224732, 0.00528425487926061,
       -3739.49980126629},
      {0.0, 0.05, 0.0, 7000.0, 216.584805192793, 0.0484496790110839, 5.28905002036225, 0.00441072833280538,
       -4361.13839111487},
      {0.05, 0.08, 0.03, 3000.0, 58.0489418826577, 0.012901695099673, 1.15326817146031, 0.0113924055316847,
       -2704.3935883103},
      {0.05, 0.08, 0.03, 5000.0, 120.3741971523, 0.0218880057946371, 0.984945729066706, 0.00885265082262921,
       -4223.3754413342},
      {0.05, 0.08, 0.03, 7000.0, 185.231356085784, 0.029611089900691, -0.0940281302625385, 0.00689108621118096,
       -5323.01847907332},
      {-0.1, -0.12, -0.05, 3000.0, -25.5481249387578, 0.00709001469516888, 5.44126002017309, 0.00624011294125543,
       2476.50345336056},
      {-0.1, -0.12, -0.05, 5000.0, -70.3359814513786, 0.0118676445022689, 8.72901635335067, 0.00903051992065313,
       3998.0127260911},
      {-0.1, -0.12, -0.05, 7000.0, -125.0967110464, 0.0152863232954181, 11.5096538723804, 0.0115566789409751,
       5330.0970687338},
  };
  expect_aligning(formula, cases, "Fy' = Gyk Fy0 at zero camber");
  // A positive ISO slip angle pushes the tire to the right and turns it back to the left: aligning.
  EXPECT_GT(cases[1].moment, 0.0);
}

// The aligning moment, MF 5.2 (MF-Tyre 5.2 / ADAMS PAC2002, the first edition's eqs. 4.E31-4.E49 and
// combined 4.E71-4.E78), against the Python below, written from those equations independently of this
// code. The same coefficients as the MF 6.1 test plus 5.2's own camber terms (QBZ4, LGAZ, PHY3), so the
// cases at zero camber agree with the 6.1 test's to the last digit and the others show where the
// versions part: gamma_z = gamma LGAZ (not sin gamma), a signed QDZ3 gamma_z, no QBZ6/QDZ10/QDZ11, and
// Fy' = Fy - SVyk at the tire's camber (5.2 keeps the camber thrust at the trail; 6.1 does not):
//   (the 6.1 test's globals, and) QBZ4 = 0.6; PHY3 = 0.02; LGAZ = 0.8
//   def mf(k, a, g, Fz): as the 6.1 test's, except SVy = Fz * (-0.15) * g and SHy = PHY3 * g
//   def mz(k, a, g, Fz):
//       f = mf(k, a, g, Fz); dfz = f['dfz']; gz = g * LGAZ
//       at = a + QHZ1 + QHZ2 * dfz + (QHZ3 + QHZ4 * dfz) * gz
//       ar = a + f['SHy'] + f['SVy'] / f['Kyap']
//       Bt = (QBZ1 + QBZ2 * dfz + QBZ3 * dfz ** 2) * (1 + QBZ4 * gz + QBZ5 * abs(gz))
//       Dt = Fz * (QDZ1 + QDZ2 * dfz) * (1 + QDZ3 * gz + QDZ4 * gz ** 2) * (R0 / Fz0)
//       Et = min(1, (QEZ1 + QEZ2 * dfz + QEZ3 * dfz ** 2) * (1 + (QEZ4 + QEZ5 * gz) * (2 / pi) * atan(Bt * QCZ1 * at)))
//       Br = QBZ9 + QBZ10 * f['By'] * f['Cy']; cosa = 1 / sqrt(1 + a * a)
//       Dr = Fz * ((QDZ6 + QDZ7 * dfz) + (QDZ8 + QDZ9 * dfz) * gz) * R0
//       w = f['Kx'] / f['Kyap'] * k
//       ate = copysign(sqrt(at ** 2 + w ** 2), at); are = copysign(sqrt(ar ** 2 + w ** 2), ar)
//       t = Dt * cos(QCZ1 * atan(Bt * ate - Et * (Bt * ate - atan(Bt * ate)))) * cosa
//       Mzr = Dr * cos(atan(Br * are)) * cosa
//       s = R0 * (SSZ1 + SSZ2 * (f['Fy'] / Fz0) + (SSZ3 + SSZ4 * dfz) * gz)
//       return -t * f['Fy_trail'] + Mzr + s * f['Fx'], t, Mzr, s, f['Fy_trail']
TEST(MagicFormula6, Mf52AligningMomentAtThreeLoadsMatchesTheHandComputedFormula) {
  MagicFormulaCoefficientSet c = aligning_test_coefficients();  // QBZ6, QDZ10, QDZ11 do not act in 5.2
  c.version = MagicFormulaVersion::mf52;
  c.fittyp = 6;
  c.PKY6 = 0.0;  // 6.1's camber stiffness: not in 5.2 (the reader warns it in a 5.2 file)
  c.QBZ4 = 0.6, c.PHY3 = 0.02, c.LGAZ = 0.8;
  const MagicFormula6 formula{c};
  const AligningCase cases[] = {
      {0.0, 0.05, 0.0, 3000.0, 57.8568606493205, 0.0211778033764631, 3.75632183704303, 0.00694929450563779,
       -2554.5868875336},
      {0.0, 0.05, 0.0, 5000.0, 136.438172048819, 0.0351327977613699, 5.05908180224732, 0.00528425487926061,
       -3739.49980126629},
      {0.0, 0.05, 0.0, 7000.0, 216.584805192793, 0.0484496790110839, 5.28905002036226, 0.00441072833280538,
       -4361.13839111487},
      {0.05, 0.08, 0.03, 3000.0, 56.1978822783244, 0.012667970057691, 1.54571292754526, 0.0104676557697043,
       -2718.18686065888},
      {0.05, 0.08, 0.03, 5000.0, 117.516024717934, 0.0215172778431582, 1.6504203022396, 0.00802044500920639,
       -4250.11485248186},
      {0.05, 0.08, 0.03, 7000.0, 181.890619204422, 0.029113322051794, 0.8453992147048, 0.00616856211719054,
       -5366.78908503177},
      {-0.1, -0.12, -0.05, 3000.0, -29.5588392091927, 0.00713445033688483, 4.96995005033094, 0.00778317819214216,
       2491.66017480836},
      {-0.1, -0.12, -0.05, 5000.0, -76.5752388407291, 0.0119100520491697, 7.89130413215315, 0.0104320664666059,
       4025.28804974198},
      {-0.1, -0.12, -0.05, 7000.0, -133.251837453205, 0.0153366388527812, 10.2565431995288, 0.0128076212571123,
       5373.55274110551},
  };
  expect_aligning(formula, cases, "Fy' = Fy - SVyk at this camber");
}

// On a wheel of the side the file does not describe, the tire is the mirror image: the same forces as
// evaluate_on_wheel bit for bit, and the moment the negative of the file's at -alpha, -gamma, so that a
// symmetric steer gives opposite moments on the two front wheels.
TEST(MagicFormula6, AligningMomentOnTheOtherSideIsTheMirrorImage) {
  const MagicFormula6Tire tire{shipped_tire()};
  TireInput left = TireInput::from_slip(0.03, 0.06, 5200.0, 0.9);
  left.camber = 0.02;
  TireInput right = left;
  right.slip_velocity_lateral = -left.slip_velocity_lateral;
  right.camber = -left.camber;
  TireAligning on_left, on_right;
  const TireForces forces_left = tire.evaluate_with_aligning(left, wheel::front_left, on_left);
  const TireForces forces_right = tire.evaluate_with_aligning(right, wheel::front_right, on_right);
  const TireForces plain_right = tire.evaluate_on_wheel(right, wheel::front_right);
  EXPECT_EQ(forces_right.lateral, plain_right.lateral);
  EXPECT_EQ(forces_right.longitudinal, plain_right.longitudinal);
  EXPECT_EQ(forces_right.lateral_relaxation_speed, plain_right.lateral_relaxation_speed);
  EXPECT_EQ(forces_right.lateral, -forces_left.lateral);
  EXPECT_EQ(on_right.aligning_moment, -on_left.aligning_moment);
  EXPECT_EQ(on_right.pneumatic_trail, on_left.pneumatic_trail);
  EXPECT_EQ(on_right.lateral_off_trail, -on_left.lateral_off_trail);
  EXPECT_LT(on_left.aligning_moment, 0.0) << "a leftward force (tan alpha > 0 here) is turned back to the right";
  // The parts rebuild the steady moment from the steady forces (what the kingpin torque applies).
  for (const auto& [forces, a] : {std::pair{forces_left, on_left}, std::pair{forces_right, on_right}}) {
    const double rebuilt = -a.pneumatic_trail * (forces.lateral - a.lateral_off_trail) + a.residual_torque +
                           a.moment_arm * forces.longitudinal;
    EXPECT_NEAR(rebuilt, a.aligning_moment, 1e-9 * std::abs(a.aligning_moment));
  }
}

// Combined slip reaches past the pure-slip peak: at kappa = tan(alpha) = 0.1 and FNOMIN the file's weights
// (RBX1 = 12, RBY1 = 10, relaxed by RBX2 = RBY2 = 10) keep 0.76 of Fx0 and 0.80 of Fy0, a resultant of
// 1.081 Fz (the Python above: comb(0.1, 0.1, 5000) = (3810.06, -3837.03) N) against max(Dx, Dy) =
// 1.0 Fz. That is the file's tire, so the carcass must transmit it once its deflection has settled; a
// clip at the pure-slip peak cut it by 7.5 % (up to 13 % in model_digest's volvo_s90 drives).
TEST(MagicFormula6, TheSettledCarcassTransmitsTheCombinedSlipForceBeyondThePurePeak) {
  TireParameters parameters = shipped_tire();
  parameters.relaxation_length_longitudinal = 0.2;  // volvo_s90's carcass
  parameters.relaxation_length_lateral = 0.6;
  parameters.low_speed_damping_time = 0.04;
  parameters.low_speed_damping_speed = 1.0;
  const MagicFormula6Tire tire{parameters};
  const TireInput input = TireInput::from_slip(0.1, 0.1, 5000.0, 1.0);
  const TireForces steady = tire.evaluate(input, Axle::front);
  expect_close(steady.longitudinal, 3810.058689703638, "Fx", 5000.0);
  expect_close(steady.lateral, 3837.031838264143, "Fy (to the wheel's left)", 5000.0);
  const double resultant = std::hypot(steady.longitudinal, steady.lateral);
  const double peak = tire.force_limit(TireInput::from_slip(0.0, 0.0, 5000.0, 1.0), {});
  EXPECT_NEAR(peak, 5000.0, 1e-9);
  EXPECT_NEAR(tire.force_limit(input, steady), resultant, 1e-9);

  // The deflection's rate is linear in the deflection, relax * (F/k - u): two evaluations give the
  // settled deflection F/k, where the carcass passes the steady force on (above the damping speed).
  const TireCarcass carcass{parameters, tire, {5000.0, 5000.0, 5000.0, 5000.0}, 0.001};
  const double rolling_speed = 20.0;
  const double limit = tire.force_limit(input, steady);
  const CarcassDeflection probe{1e-3, 1e-3};
  const CarcassResponse at_rest = carcass.respond(wheel::front_left, steady, {0.0, 0.0}, rolling_speed, limit);
  const CarcassResponse probed = carcass.respond(wheel::front_left, steady, probe, rolling_speed, limit);
  const CarcassDeflection settled{
      at_rest.rate.longitudinal * probe.longitudinal / (at_rest.rate.longitudinal - probed.rate.longitudinal),
      at_rest.rate.lateral * probe.lateral / (at_rest.rate.lateral - probed.rate.lateral)};
  const CarcassResponse response = carcass.respond(wheel::front_left, steady, settled, rolling_speed, limit);
  EXPECT_NEAR(response.force.longitudinal, steady.longitudinal, 1e-6 * resultant);
  EXPECT_NEAR(response.force.lateral, steady.lateral, 1e-6 * resultant);
  EXPECT_GT(std::hypot(response.force.longitudinal, response.force.lateral), 1.07 * peak);
}

// The vehicle runs the formula without its camber terms (it has no camber yet): that must be the full
// formula at gamma = 0 bit for bit, signed zeros included (zero slips of either sign, shifts that add
// a signed zero), for MF 6.1 and 5.2 and for a file with the shift, curvature and SVyk terms set.
TEST(MagicFormula6, WithoutCamberIsTheFullFormulaAtZeroCamberBitForBit) {
  MagicFormulaCoefficientSet shifted = shipped();
  shifted.PHX1 = 0.002, shifted.PVY1 = 0.01, shifted.RHX1 = 0.01, shifted.RHY1 = -0.02, shifted.REX1 = -0.3;
  shifted.RVY1 = 0.05, shifted.RVY4 = 5.0, shifted.RVY5 = 1.9, shifted.RVY6 = 8.0, shifted.PEY3 = 0.1;
  MagicFormulaCoefficientSet mf52 = shipped();
  mf52.version = MagicFormulaVersion::mf52;
  const double slips[] = {-0.0, 0.0, 1e-9, -0.004, 0.03, -0.2, 0.7, -1.0, 5.0};
  for (const MagicFormulaCoefficientSet* c : {&shipped(), static_cast<const MagicFormulaCoefficientSet*>(&shifted),
                                              static_cast<const MagicFormulaCoefficientSet*>(&mf52)}) {
    const MagicFormula6 formula{*c};
    for (double kappa : slips)
      for (double alpha : slips)
        for (double load : {300.0, 5000.0, 9000.0})
          for (double mu : {0.1, 1.0, 1.3}) {
            const MagicFormulaSlipForces full = formula.evaluate(kappa, alpha, 0.0, load, mu);
            const MagicFormulaSlipForces fast = formula.evaluate_without_camber(kappa, alpha, load, mu);
            EXPECT_EQ(std::memcmp(&full, &fast, sizeof full), 0)
                << "kappa " << kappa << " alpha " << alpha << " Fz " << load << " mu " << mu << ": Fx "
                << full.longitudinal << " / " << fast.longitudinal << ", Fy " << full.lateral << " / " << fast.lateral;
          }
  }
}

// Camber (not used by the vehicle yet, see docs/model.md section 7): MF 6.1 camber thrust
// Kyg0 gamma through the shift SHy; a positive (ISO) inclination pushes towards -y for PKY6 < 0.
TEST(MagicFormula6, CamberGivesAThrustTowardsTheLeanSide) {
  const MagicFormula6 formula{shipped()};
  EXPECT_LT(formula.evaluate(0.0, 0.0, 0.03, 5000.0, 1.0).lateral, -50.0);
  EXPECT_GT(formula.evaluate(0.0, 0.0, -0.03, 5000.0, 1.0).lateral, 50.0);
}

// The tire model hands the wheel's camber to the formula (ISO signs, the model's tan(alpha) turned
// into the file's alpha*); on a wheel of the other side the camber is mirrored with the slip angle, so
// a camber leaning both wheels' tops to the right pushes both to the right.
TEST(MagicFormula6, TheWheelsCamberReachesTheFormulaAndIsMirroredOnTheOtherSide) {
  const MagicFormula6Tire tire{shipped_tire()};
  TireInput input = TireInput::from_slip(0.02, 0.04, 5200.0, 0.9);
  input.camber = 0.03;
  const MagicFormulaSlipForces f = tire.formula().evaluate(0.02, -0.04, 0.03, 5200.0, 0.9);
  const TireForces left = tire.evaluate_on_wheel(input, wheel::front_left);
  EXPECT_EQ(left.lateral, f.lateral);
  EXPECT_EQ(left.longitudinal, f.longitudinal);
  const MagicFormulaSlipForces mirror = tire.formula().evaluate(0.02, 0.04, -0.03, 5200.0, 0.9);
  const TireForces right = tire.evaluate_on_wheel(input, wheel::front_right);
  EXPECT_EQ(right.lateral, -mirror.lateral);
  EXPECT_EQ(right.longitudinal, mirror.longitudinal);
  TireInput lean = TireInput::from_slip(0.0, 0.0, 5000.0, 1.0);
  lean.camber = 0.03;  // both tops to the right
  EXPECT_LT(tire.evaluate_on_wheel(lean, wheel::front_left).lateral, -50.0);
  EXPECT_LT(tire.evaluate_on_wheel(lean, wheel::front_right).lateral, -50.0);
}

// MF 5.2 (FITTYP 6) differs in the camber terms: the shift is PHY3 gamma, not Kyg0 gamma / Kya.
TEST(MagicFormula6, Mf52UsesItsOwnCamberShift) {
  MagicFormulaCoefficientSet c = shipped();
  c.version = MagicFormulaVersion::mf52;
  c.fittyp = 6;
  c.PKY6 = 0.0;
  c.PVY3 = 0.0;
  c.PHY3 = 0.01;
  const MagicFormula6 formula{c};
  // alpha_y = alpha + 0.01 * gamma: the force at alpha = -0.01 gamma is zero.
  EXPECT_NEAR(formula.evaluate(0.0, -0.01 * 0.05, 0.05, 5000.0, 1.0).lateral, 0.0, 1e-6);
}

// Eq. 4.E13: mu_x falls with the camber itself, (1 - PDX3 gamma^2), where the lateral friction and the
// stiffnesses take gamma* = sin(gamma). At 0.3 rad and PDX3 = 2 the two differ by 0.6 % of mu_x.
TEST(MagicFormula6, TheLongitudinalFrictionFallsWithTheSquareOfTheCamberAngleItself) {
  MagicFormulaCoefficientSet c = shipped();
  c.PDX3 = 2.0;
  const MagicFormula6 formula{c};
  const double gamma = 0.3;
  const double level = formula.evaluate(0.0, 0.0, 0.0, 5000.0, 1.0).longitudinal_friction;
  const double cambered = formula.evaluate(0.0, 0.0, gamma, 5000.0, 1.0).longitudinal_friction;
  EXPECT_NEAR(cambered / level, 1.0 - 2.0 * gamma * gamma, 1e-12);
}

// MF 5.2 has no pressure terms, no camber in its combined-slip weights and other camber terms in its
// aligning moment: a 5.2 file that carries 6.1's PPX*/PPY*/PPZ*/RBX3/RBY4/QBZ6/QDZ10/QDZ11 (a file written
// for 6.1 under FITTYP 6) gives the forces and the moment of the file without them.
TEST(MagicFormula6, Mf52IgnoresTheCoefficientsOnlyMf61Has) {
  MagicFormulaCoefficientSet plain = shipped();
  plain.version = MagicFormulaVersion::mf52;
  plain.fittyp = 6;
  plain.PKY6 = 0.0;
  plain.PKY7 = 0.0;
  plain.NOMPRES = 2.2e5;
  plain.INFLPRES = 1.8e5;  // dpi = -0.18
  MagicFormulaCoefficientSet extra = plain;
  extra.PPX1 = -0.5, extra.PPX3 = -0.9, extra.PPY3 = -0.6, extra.PPY4 = 0.3;
  extra.RBX3 = 3000.0, extra.RBY4 = 30.0;
  extra.PPZ1 = 0.4, extra.PPZ2 = 0.5, extra.QBZ6 = 2.0, extra.QDZ10 = 0.3, extra.QDZ11 = 0.1;
  const MagicFormula6 without{plain}, with{extra};
  for (const double gamma : {0.0, 0.05}) {
    MagicFormulaSlipForces a, b;
    const double moment_a = without.aligning(0.1, 0.08, gamma, 5000.0, 1.0, a).aligning_moment;
    const double moment_b = with.aligning(0.1, 0.08, gamma, 5000.0, 1.0, b).aligning_moment;
    EXPECT_EQ(a.longitudinal, b.longitudinal) << gamma;
    EXPECT_EQ(a.lateral, b.lateral) << gamma;
    EXPECT_EQ(moment_a, moment_b) << gamma;
  }
  // The same coefficients under MF 6.1 do act (the test would pass trivially otherwise).
  extra.version = plain.version = MagicFormulaVersion::mf61;
  extra.fittyp = plain.fittyp = 61;
  EXPECT_NE(MagicFormula6{extra}.evaluate(0.1, 0.08, 0.05, 5000.0, 1.0).longitudinal,
            MagicFormula6{plain}.evaluate(0.1, 0.08, 0.05, 5000.0, 1.0).longitudinal);
  extra.PPX1 = extra.PPX3 = extra.PPY3 = extra.PPY4 = extra.RBX3 = extra.RBY4 = 0.0;  // the moment's terms alone
  MagicFormulaSlipForces ignored;
  EXPECT_NE(MagicFormula6{extra}.aligning(0.1, 0.08, 0.05, 5000.0, 1.0, ignored).aligning_moment,
            MagicFormula6{plain}.aligning(0.1, 0.08, 0.05, 5000.0, 1.0, ignored).aligning_moment);
}

// A fit with the lateral friction's sign flipped (PDY1 < 0, as in Goodyear's MF-Tyre 5.0 exports that
// Chrono ships) is the same tire: D_y and B_y change sign together, and the formula's F_y, also in
// combined slip with a slip-ratio-induced side force, is the reader's positive-friction tire's.
TEST(MagicFormula6, AFitWithTheLateralFrictionsSignFlippedIsReadAsTheSameTire) {
  MagicFormulaCoefficientSet flipped = shipped();
  flipped.PDY1 = -flipped.PDY1, flipped.PDY2 = -flipped.PDY2;
  flipped.RVY1 = 0.02, flipped.RVY2 = -0.01, flipped.RVY5 = 1.9, flipped.RVY6 = 10.0;
  const TirFile read = parse_tir(write_tir(flipped), "flipped.tir");
  ASSERT_EQ(read.warnings.size(), 1U);
  EXPECT_NE(read.warnings[0].find("PDY1 = -0.9"), std::string::npos) << read.warnings[0];
  EXPECT_EQ(read.coefficients.PDY1, shipped().PDY1);
  EXPECT_EQ(read.coefficients.RVY1, -0.02);
  const MagicFormula6 raw{flipped}, as_read{read.coefficients};
  for (const double load : loads) {
    for (const double kappa : {0.0, 0.05, -0.2}) {
      for (const double tan_alpha : {0.02, -0.1, 0.3}) {
        const double expected = raw.evaluate(kappa, tan_alpha, 0.0, load, 1.0).lateral;
        EXPECT_NEAR(as_read.evaluate(kappa, tan_alpha, 0.0, load, 1.0).lateral, expected, 1e-9 * std::abs(expected))
            << load << " " << kappa << " " << tan_alpha;
      }
    }
  }
}

}  // namespace
}  // namespace hilemu::emulator
