#include "ratslam/pose_cells.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ratslam/angles.h"

namespace ratslam {
namespace {

PoseCellParams DefaultParams() { return PoseCellParams{}; }  // 21 x 21 x 36, 1 m cells

// Signed shortest difference a - b on a ring of n cells, in (-n/2, n/2].
double RingDiff(double a, double b, double n) {
  double d = std::fmod(a - b, n);
  if (d > n / 2) d -= n;
  if (d <= -n / 2) d += n;
  return d;
}

double Wrapped(double v, double n) {
  double m = std::fmod(v, n);
  return m < 0 ? m + n : m;
}

// Radians of rotation that move a packet by `cells` theta layers.
double LayersToRad(double cells, int dim_th) { return cells * 2 * kPi / dim_th; }

double MinActivity(const PoseCellNetwork& pc) {
  double m = pc.activity().front();
  for (double v : pc.activity()) m = std::min(m, v);
  return m;
}

TEST(PoseCells, ConstructorStartsWithOnePacketInTheMiddle) {
  const PoseCellNetwork pc(DefaultParams());
  EXPECT_DOUBLE_EQ(pc.Sum(), 1.0);
  EXPECT_DOUBLE_EQ(pc.activity(10, 10, 18), 1.0);
  const PoseCellPose best = pc.BestPose();
  EXPECT_DOUBLE_EQ(best.x, 10);
  EXPECT_DOUBLE_EQ(best.y, 10);
  EXPECT_DOUBLE_EQ(best.th, 18);
}

TEST(PoseCells, RejectsEvenKernelsAndTinyNetworks) {
  PoseCellParams p = DefaultParams();
  p.excite_dim = 6;
  EXPECT_THROW(PoseCellNetwork{p}, std::invalid_argument);
  p = DefaultParams();
  p.dim_th = 2;
  EXPECT_THROW(PoseCellNetwork{p}, std::invalid_argument);
}

TEST(PoseCells, ActivityStaysNormalised) {
  PoseCellNetwork pc(DefaultParams());
  pc.Reset({4, 17, 33});
  EXPECT_NEAR(pc.Sum(), 1.0, 1e-12);
  const double moves[][2] = {{0.7, 0.05}, {3.0, -0.4}, {5.5, 1.3}, {-2.25, 0.0}, {0.0, -7.0}};
  for (int round = 0; round < 40; ++round) {
    pc.Step();
    ASSERT_NEAR(pc.Sum(), 1.0, 1e-12) << "after Step, round " << round;
    const double* m = moves[round % 5];
    pc.PathIntegrate(m[0], m[1]);
    ASSERT_NEAR(pc.Sum(), 1.0, 1e-12) << "path integration must conserve activity, round " << round;
    ASSERT_GE(MinActivity(pc), 0.0);
    if (round % 3 == 0) {
      pc.Inject({double(round % 21), 3.0, double(round % 36)}, 0.15);
      // Injection adds exactly its energy; the next Step normalises again.
      ASSERT_NEAR(pc.Sum(), 1.15, 1e-12);
    }
  }
  pc.Step();
  EXPECT_NEAR(pc.Sum(), 1.0, 1e-12);
}

TEST(PoseCells, StepKeepsASymmetricPacketInPlace) {
  PoseCellNetwork pc(DefaultParams());
  const PoseCellPose start{3, 17, 30};
  pc.Reset(start);
  for (int i = 0; i < 50; ++i) pc.Step();
  EXPECT_LT(pc.Distance(pc.BestPose(), start), 1e-6);
  // The attractor keeps a compact packet: most activity within the decoding window.
  double near = 0;
  for (int t = 27; t <= 33; ++t)
    for (int y = 14; y <= 20; ++y)
      for (int x = 0; x <= 6; ++x) near += pc.activity(x, y, t);
  EXPECT_GT(near, 0.9);
}

struct MoveCase {
  PoseCellPose start;
  int layer;        // theta layer, i.e. heading layer * 10 degrees
  double cells;     // translation in cells
};

// Expected position after moving `cells` along the heading of `layer`.
PoseCellPose Expected(const MoveCase& c, const PoseCellNetwork& pc) {
  const double h = pc.HeadingRad(c.layer);
  const double n = pc.params().dim_xy;
  return {Wrapped(c.start.x + c.cells * std::cos(h), n), Wrapped(c.start.y + c.cells * std::sin(h), n),
          c.start.th};
}

void ExpectPose(const PoseCellNetwork& pc, const PoseCellPose& got, const PoseCellPose& want,
                double tolerance, const std::string& what) {
  const double n = pc.params().dim_xy, nt = pc.params().dim_th;
  EXPECT_NEAR(RingDiff(got.x, want.x, n), 0.0, tolerance) << what << ": x " << got.x << " want " << want.x;
  EXPECT_NEAR(RingDiff(got.y, want.y, n), 0.0, tolerance) << what << ": y " << got.y << " want " << want.y;
  EXPECT_NEAR(RingDiff(got.th, want.th, nt), 0.0, tolerance) << what << ": th " << got.th << " want " << want.th;
}

// Starts near a boundary so every case crosses one: x at 0 / dim, y at 0 / dim, or both.
const MoveCase kMoves[] = {
    {{19, 10, 0}, 0, 3.0},     // heading 0: x 19 -> 22 = 1
    {{18, 10, 0}, 0, 5.5},     // x 18 -> 23.5 = 2.5
    {{10, 19, 9}, 9, 3.0},     // heading 90 deg: y 19 -> 1
    {{10, 17, 9}, 9, 5.5},     // y 17 -> 1.5
    {{1, 10, 18}, 18, 3.0},    // heading 180 deg: x 1 -> -2 = 19
    {{2, 10, 18}, 18, 5.5},    // x 2 -> -3.5 = 17.5
    {{10, 1, 27}, 27, 3.0},    // heading 270 deg: y 1 -> 19
    {{10, 2, 27}, 27, 5.5},    // y 2 -> 17.5
    {{19, 19, 4}, 4, 3.0},     // heading 40 deg: both x and y wrap upwards
    {{18, 19, 4}, 4, 5.5},
    {{19, 2, 31}, 31, 5.5},    // heading 310 deg: x wraps upwards, y downwards
    {{1, 1, 23}, 23, 3.0},     // heading 230 deg: both wrap downwards
};

TEST(PoseCells, PathIntegrationMovesASingleCellPacketExactly) {
  PoseCellNetwork pc(DefaultParams());
  for (const MoveCase& c : kMoves) {
    pc.Reset(c.start);
    pc.PathIntegrate(c.cells * pc.params().cell_size_m, 0.0);
    std::ostringstream what;
    what << "layer " << c.layer << ", " << c.cells << " cells from (" << c.start.x << ", " << c.start.y << ")";
    // All activity stays in the start layer, split bilinearly over at most 4 cells.
    double in_layer = 0;
    for (int y = 0; y < 21; ++y)
      for (int x = 0; x < 21; ++x) in_layer += pc.activity(x, y, c.layer);
    EXPECT_NEAR(in_layer, 1.0, 1e-12) << what.str();
    ExpectPose(pc, pc.BestPose(), Expected(c, pc), 0.03, what.str());
    // Every case crosses a boundary of the grid.
    const double h = pc.HeadingRad(c.layer);
    const double rx = c.start.x + c.cells * std::cos(h), ry = c.start.y + c.cells * std::sin(h);
    EXPECT_TRUE(rx < 0 || rx >= 21 || ry < 0 || ry >= 21) << what.str();
  }
}

TEST(PoseCells, PathIntegrationMovesASettledPacket) {
  // A packet shaped by the attractor spreads over several theta layers; each layer moves along
  // its own heading, so the decoded centre follows the packet's central heading.
  PoseCellNetwork pc(DefaultParams());
  for (const MoveCase& c : kMoves) {
    pc.Reset(c.start);
    for (int i = 0; i < 10; ++i) pc.Step();
    pc.PathIntegrate(c.cells * pc.params().cell_size_m, 0.0);
    std::ostringstream what;
    what << "settled, layer " << c.layer << ", " << c.cells << " cells";
    // The spread over headings shortens the mean move by about 1.5 %.
    ExpectPose(pc, pc.BestPose(), Expected(c, pc), 0.1, what.str());
  }
}

TEST(PoseCells, PathIntegrationInManySmallStepsWithDynamics) {
  // The pipeline's loop: Step, then a small move. 11 x 0.5 cells = 5.5 cells.
  for (const MoveCase& c : kMoves) {
    if (c.cells != 5.5) continue;
    PoseCellNetwork pc(DefaultParams());
    pc.Reset(c.start);
    for (int i = 0; i < 10; ++i) pc.Step();
    for (int i = 0; i < 11; ++i) {
      pc.Step();
      pc.PathIntegrate(0.5 * pc.params().cell_size_m, 0.0);
    }
    std::ostringstream what;
    what << "11 x 0.5 cells, layer " << c.layer;
    ExpectPose(pc, pc.BestPose(), Expected(c, pc), 0.25, what.str());
  }
}

TEST(PoseCells, CellSizeScalesTranslation) {
  PoseCellParams p = DefaultParams();
  p.cell_size_m = 2.0;
  PoseCellNetwork pc(p);
  pc.Reset({5, 5, 0});
  pc.PathIntegrate(6.0, 0.0);  // 6 m = 3 cells
  EXPECT_NEAR(pc.BestPose().x, 8.0, 1e-9);
  EXPECT_NEAR(pc.BestPose().y, 5.0, 1e-9);
}

TEST(PoseCells, RotationAcrossThetaLayersWraps) {
  PoseCellNetwork pc(DefaultParams());
  const int nt = pc.params().dim_th;
  struct Case {
    double start, layers;
  };
  const Case cases[] = {{34, 3}, {35, 1.5}, {1, -3}, {0, -0.5}, {2, -4.25}, {20, 36}, {5, 2.75}};
  for (const Case& c : cases) {
    pc.Reset({7, 12, c.start});
    pc.PathIntegrate(0.0, LayersToRad(c.layers, nt));
    const PoseCellPose best = pc.BestPose();
    const double want = Wrapped(c.start + c.layers, nt);
    EXPECT_NEAR(RingDiff(best.th, want, nt), 0.0, 0.03) << "from " << c.start << " by " << c.layers;
    EXPECT_NEAR(best.x, 7.0, 1e-9);
    EXPECT_NEAR(best.y, 12.0, 1e-9);
    EXPECT_NEAR(pc.Sum(), 1.0, 1e-12);
  }
  // A whole turn puts every cell back where it was.
  pc.Reset({7, 12, 3});
  for (int i = 0; i < 5; ++i) pc.Step();
  const std::vector<double> before = pc.activity();
  pc.PathIntegrate(0.0, 2 * kPi);
  for (size_t i = 0; i < before.size(); ++i) ASSERT_NEAR(pc.activity()[i], before[i], 1e-15);
}

TEST(PoseCells, RotationOfASettledPacket) {
  PoseCellNetwork pc(DefaultParams());
  pc.Reset({7, 12, 35});
  for (int i = 0; i < 10; ++i) pc.Step();
  pc.PathIntegrate(0.0, LayersToRad(2.5, 36));  // 35 -> 37.5 = 1.5
  EXPECT_NEAR(RingDiff(pc.BestPose().th, 1.5, 36), 0.0, 0.05);
  pc.PathIntegrate(0.0, LayersToRad(-4.0, 36));  // 1.5 -> -2.5 = 33.5
  EXPECT_NEAR(RingDiff(pc.BestPose().th, 33.5, 36), 0.0, 0.05);
}

TEST(PoseCells, TranslateThenRotateInOneCall) {
  PoseCellNetwork pc(DefaultParams());
  pc.Reset({10, 10, 9});  // heading 90 deg
  pc.PathIntegrate(4.0, LayersToRad(-9, 36));
  const PoseCellPose best = pc.BestPose();
  // Moves along the old heading (+y), then turns to layer 0.
  EXPECT_NEAR(best.x, 10.0, 1e-6);
  EXPECT_NEAR(best.y, 14.0, 1e-6);
  EXPECT_NEAR(RingDiff(best.th, 0.0, 36), 0.0, 1e-6);
}

TEST(PoseCells, InjectionPullsThePacketToTheLinkedPose) {
  PoseCellNetwork pc(DefaultParams());
  const PoseCellPose home{5, 5, 5}, linked{15, 14, 25};
  pc.Reset(home);
  for (int i = 0; i < 10; ++i) pc.Step();
  ASSERT_LT(pc.Distance(pc.BestPose(), home), 0.1);
  ASSERT_GT(pc.Distance(home, linked), 10);
  // Each frame: inject, then the attractor step (the pipeline's order). Count the frames until
  // the decoded pose is at the linked pose after the step.
  int frames = 0;
  while (frames < 200) {
    pc.Inject(linked, 0.15);
    pc.Step();
    ++frames;
    if (pc.Distance(pc.BestPose(), linked) < 0.5) break;
  }
  EXPECT_LT(frames, 60);
  // Keep injecting a while so the new packet takes over, then let the network run on its own.
  for (int i = 0; i < 20; ++i) {
    pc.Inject(linked, 0.15);
    pc.Step();
  }
  for (int i = 0; i < 20; ++i) pc.Step();
  EXPECT_LT(pc.Distance(pc.BestPose(), linked), 0.5) << "after " << frames << " injections";
  // The old packet is gone, not merely outweighed.
  EXPECT_LT(pc.activity(5, 5, 5), 1e-6);
  EXPECT_GT(pc.activity(15, 14, 25), 0.03);
}

TEST(PoseCells, InjectTargetsTheNearestCellWithWrapping) {
  PoseCellNetwork pc(DefaultParams());
  pc.Reset({10, 10, 10});
  pc.Inject({20.6, -0.4, 35.7}, 0.25);  // rounds to (21, 0, 36) = (0, 0, 0)
  EXPECT_DOUBLE_EQ(pc.activity(0, 0, 0), 0.25);
  pc.Inject({3.4, 4.5, 6.49}, 0.5);  // (3, 5, 6): halves round away from zero
  EXPECT_DOUBLE_EQ(pc.activity(3, 5, 6), 0.5);
  EXPECT_DOUBLE_EQ(pc.Sum(), 1.75);
}

TEST(PoseCells, DistanceWrapsOnEveryAxis) {
  const PoseCellNetwork pc(DefaultParams());
  EXPECT_NEAR(pc.Distance({0.5, 3, 3}, {20.5, 3, 3}), 1.0, 1e-12);
  EXPECT_NEAR(pc.Distance({3, 0, 3}, {3, 20, 3}), 1.0, 1e-12);
  EXPECT_NEAR(pc.Distance({3, 3, 0.25}, {3, 3, 35.75}), 0.5, 1e-12);
  EXPECT_NEAR(pc.Distance({1, 20, 35}, {20, 1, 0}), std::sqrt(2.0 * 2 + 2 * 2 + 1), 1e-12);
  EXPECT_NEAR(pc.Distance({0, 0, 0}, {10.5, 0, 0}), 10.5, 1e-12);  // the farthest on 21 cells
  EXPECT_NEAR(pc.Distance({0, 0, 0}, {0, 0, 18}), 18.0, 1e-12);    // the farthest on 36 layers
  EXPECT_NEAR(pc.Distance({-1, 22, 37}, {20, 1, 1}), 0.0, 1e-12);  // out-of-range inputs wrap
  EXPECT_DOUBLE_EQ(pc.Distance({2, 9, 30}, {19, 4, 1}), pc.Distance({19, 4, 1}, {2, 9, 30}));
  EXPECT_EQ(pc.Distance({2, 9, 30}, {2, 9, 30}), 0.0);
}

TEST(PoseCells, HeadingOfLayers) {
  const PoseCellNetwork pc(DefaultParams());
  EXPECT_NEAR(pc.HeadingRad(0), 0.0, 1e-12);
  EXPECT_NEAR(pc.HeadingRad(9), kPi / 2, 1e-12);
  EXPECT_NEAR(pc.HeadingRad(18), kPi, 1e-12);
  EXPECT_NEAR(pc.HeadingRad(36), 0.0, 1e-12);
  EXPECT_NEAR(pc.HeadingRad(-9), 3 * kPi / 2, 1e-12);
}

TEST(PoseCells, SaveLoadRestoresActivityExactly) {
  PoseCellNetwork a(DefaultParams());
  a.Reset({3, 4, 5});
  for (int i = 0; i < 7; ++i) {
    a.Step();
    a.PathIntegrate(0.37, 0.11);
  }
  std::stringstream buffer;
  BinaryWriter w(buffer);
  a.Save(w);
  PoseCellNetwork b(DefaultParams());
  BinaryReader r(buffer);
  b.Load(r);
  EXPECT_EQ(a.activity(), b.activity());
  a.Step();
  b.Step();
  EXPECT_EQ(a.activity(), b.activity());

  PoseCellParams other = DefaultParams();
  other.dim_xy = 15;
  PoseCellNetwork c(other);
  std::stringstream again(buffer.str());
  BinaryReader r2(again);
  EXPECT_THROW(c.Load(r2), std::runtime_error);
}

}  // namespace
}  // namespace ratslam
