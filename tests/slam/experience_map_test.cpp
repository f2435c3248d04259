#include "ratslam/experience_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ratslam/angles.h"

namespace ratslam {
namespace {

double Dist(double ax, double ay, double bx, double by) { return std::hypot(ax - bx, ay - by); }

TEST(ExperienceMap, WrapPi) {
  EXPECT_NEAR(WrapPi(0.5), 0.5, 1e-15);
  EXPECT_NEAR(WrapPi(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(WrapPi(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(WrapPi(kPi), kPi, 1e-12);    // (-pi, pi]
  EXPECT_NEAR(WrapPi(-kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapPi(7 * kPi + 0.25), -kPi + 0.25, 1e-9);
}

TEST(ExperienceMap, IntegrateTurnsThenMoves) {
  ExperienceMap map{ExperienceMapParams{}};
  map.Create({}, 0);
  map.Integrate(2.0, kPi / 2);  // turn left, then 2 m along +y
  double x, y, th;
  map.CurrentPose(&x, &y, &th);
  EXPECT_NEAR(x, 0.0, 1e-12);
  EXPECT_NEAR(y, 2.0, 1e-12);
  EXPECT_NEAR(th, kPi / 2, 1e-12);
}

TEST(ExperienceMap, LinksStoreDistanceHeadingAndFacing) {
  ExperienceMap map{ExperienceMapParams{}};
  EXPECT_EQ(map.Create({1, 2, 3}, 7), 0);
  EXPECT_TRUE(map.links().empty());
  EXPECT_EQ(map.experience(0).template_id, 7);
  EXPECT_EQ(map.experience(0).pose_cells.th, 3);

  // 3 m ahead and 4 m to the left of experience 0, facing left.
  map.Integrate(3.0, 0.0);
  map.Integrate(0.0, kPi / 2);
  map.Integrate(4.0, 0.0);
  EXPECT_EQ(map.Create({}, 8), 1);
  ASSERT_EQ(map.links().size(), 1u);
  const Link& a = map.links()[0];
  EXPECT_EQ(a.from, 0);
  EXPECT_EQ(a.to, 1);
  EXPECT_NEAR(a.distance_m, 5.0, 1e-12);
  EXPECT_NEAR(a.heading_rad, std::atan2(4.0, 3.0), 1e-12);
  EXPECT_NEAR(a.facing_rad, kPi / 2, 1e-12);
  EXPECT_NEAR(map.experience(1).x_m, 3.0, 1e-12);
  EXPECT_NEAR(map.experience(1).y_m, 4.0, 1e-12);
  EXPECT_NEAR(map.experience(1).th_rad, kPi / 2, 1e-12);

  // From experience 1 (facing +y): 2 m straight on is heading 0 in its frame; then turn right.
  map.Integrate(2.0, 0.0);
  map.Integrate(0.0, -kPi / 2);
  map.Create({}, 9);
  const Link& b = map.links()[1];
  EXPECT_EQ(b.from, 1);
  EXPECT_EQ(b.to, 2);
  EXPECT_NEAR(b.distance_m, 2.0, 1e-12);
  EXPECT_NEAR(b.heading_rad, 0.0, 1e-12);
  EXPECT_NEAR(b.facing_rad, -kPi / 2, 1e-12);
  EXPECT_NEAR(map.experience(2).x_m, 3.0, 1e-12);
  EXPECT_NEAR(map.experience(2).y_m, 6.0, 1e-12);
  // Sideways: 1.5 m to the right of experience 2 (which faces +x) is heading -90 deg.
  map.Integrate(0.0, -kPi / 2);
  map.Integrate(1.5, 0.0);
  map.Create({}, 10);
  EXPECT_NEAR(map.links()[2].heading_rad, -kPi / 2, 1e-12);
  EXPECT_NEAR(map.links()[2].facing_rad, -kPi / 2, 1e-12);
  // Every experience lists the links that touch it.
  EXPECT_EQ(map.experience(0).links, std::vector<int>({0}));
  EXPECT_EQ(map.experience(1).links, std::vector<int>({0, 1}));
  EXPECT_EQ(map.experience(3).links, std::vector<int>({2}));
  // Consistent links: relaxation leaves the map alone.
  const std::vector<Experience> before = map.experiences();
  map.Relax(10);
  for (int i = 0; i < map.size(); ++i) {
    EXPECT_NEAR(map.experience(i).x_m, before[i].x_m, 1e-12);
    EXPECT_NEAR(map.experience(i).y_m, before[i].y_m, 1e-12);
    EXPECT_NEAR(map.experience(i).th_rad, before[i].th_rad, 1e-12);
  }
}

TEST(ExperienceMap, MoveToDoesNotDuplicateLinks) {
  ExperienceMap map{ExperienceMapParams{}};
  map.Create({}, 0);
  map.Integrate(1.0, 0.0);
  map.Create({}, 1);
  map.Integrate(1.0, 0.0);
  map.Create({}, 2);
  ASSERT_EQ(map.links().size(), 2u);
  map.MoveTo(0);  // closes 2 -> 0
  EXPECT_EQ(map.current(), 0);
  ASSERT_EQ(map.links().size(), 3u);
  EXPECT_EQ(map.links()[2].from, 2);
  EXPECT_EQ(map.links()[2].to, 0);
  map.MoveTo(2);  // 0 and 2 are linked already (in the other direction)
  map.MoveTo(0);
  map.MoveTo(1);  // 0 -> 1 exists
  map.MoveTo(1);  // to itself: nothing
  EXPECT_EQ(map.links().size(), 3u);
  EXPECT_EQ(map.current(), 1);
  // The dead reckoning restarts at the experience moved to.
  double x, y, th;
  map.CurrentPose(&x, &y, &th);
  EXPECT_NEAR(x, map.experience(1).x_m, 1e-12);
  EXPECT_NEAR(y, map.experience(1).y_m, 1e-12);
  EXPECT_THROW(map.MoveTo(3), std::out_of_range);
  EXPECT_THROW(map.MoveTo(-1), std::out_of_range);
}

struct SquareRun {
  std::vector<double> true_x, true_y;  // per experience
  double loop_error_before = 0, loop_error_after = 0;
  double map_error_before = 0, map_error_after = 0;  // mean distance to the true square
  size_t links_before_closure = 0;
};

// Where the closure link says its target should be, minus where the target is.
double LoopError(const ExperienceMap& map) {
  const Link& l = map.links().back();
  const Experience& a = map.experience(l.from);
  const Experience& b = map.experience(l.to);
  const double px = a.x_m + l.distance_m * std::cos(a.th_rad + l.heading_rad);
  const double py = a.y_m + l.distance_m * std::sin(a.th_rad + l.heading_rad);
  return Dist(px, py, b.x_m, b.y_m);
}

double MapError(const ExperienceMap& map, const SquareRun& run) {
  // Compare shapes: the map's frame is free (relaxation moves experience 0 too), so align the
  // experiences with the true poses by the best rigid motion (2-D Procrustes) first.
  const int n = map.size();
  double mx = 0, my = 0, tx = 0, ty = 0;
  for (int i = 0; i < n; ++i) {
    mx += map.experience(i).x_m / n;
    my += map.experience(i).y_m / n;
    tx += run.true_x[i] / n;
    ty += run.true_y[i] / n;
  }
  double dot = 0, cross = 0;
  for (int i = 0; i < n; ++i) {
    const double ax = map.experience(i).x_m - mx, ay = map.experience(i).y_m - my;
    const double bx = run.true_x[i] - tx, by = run.true_y[i] - ty;
    dot += ax * bx + ay * by;
    cross += ax * by - ay * bx;
  }
  const double r = std::atan2(cross, dot), c = std::cos(r), s = std::sin(r);
  double e = 0;
  for (int i = 0; i < n; ++i) {
    const double ax = map.experience(i).x_m - mx, ay = map.experience(i).y_m - my;
    e += Dist(c * ax - s * ay, s * ax + c * ay, run.true_x[i] - tx, run.true_y[i] - ty) / n;
  }
  return e;
}

// 4 sides of 10 m in 0.5 m steps, turning left at the corners, with odometry that over-reports
// every turn by 3 % and adds a heading bias per step; one experience per step; back at the start,
// facing +x again, the vehicle recognises experience 0.
SquareRun DriveSquare(ExperienceMap* map, double bias_rad_per_step, int relax_loops) {
  SquareRun run;
  map->Create({}, 0);
  run.true_x.push_back(0);
  run.true_y.push_back(0);
  double tx = 0, ty = 0, tth = 0;
  for (int side = 0; side < 4; ++side) {
    for (int step = 0; step < 20; ++step) {
      const double turn = (step == 0 && side > 0) ? kPi / 2 : 0.0;
      tth += turn;
      tx += 0.5 * std::cos(tth);
      ty += 0.5 * std::sin(tth);
      map->Integrate(0.5, turn * 1.03 + bias_rad_per_step);
      const bool home = side == 3 && step == 19;
      if (home) break;
      map->Create({}, map->size());
      run.true_x.push_back(tx);
      run.true_y.push_back(ty);
    }
  }
  EXPECT_NEAR(tx, 0.0, 1e-9);
  EXPECT_NEAR(ty, 0.0, 1e-9);
  // Turn at the last corner, so the vehicle faces the way it did at experience 0: a RatSLAM loop
  // closure is a match in pose (heading included), and the closure link constrains heading too.
  map->Integrate(0.0, kPi / 2 * 1.03 + bias_rad_per_step);
  run.links_before_closure = map->links().size();
  map->MoveTo(0);
  run.loop_error_before = LoopError(*map);
  run.map_error_before = MapError(*map, run);
  map->Relax(relax_loops);
  run.loop_error_after = LoopError(*map);
  run.map_error_after = MapError(*map, run);
  return run;
}

TEST(ExperienceMap, LoopClosureOnABiasedSquareReducesTheError) {
  ExperienceMap map{ExperienceMapParams{}};
  const SquareRun run = DriveSquare(&map, 0.004, 200);
  ASSERT_EQ(map.size(), 80);
  EXPECT_EQ(map.links().size(), run.links_before_closure + 1);
  EXPECT_EQ(map.links().back().from, 79);
  EXPECT_EQ(map.links().back().to, 0);
  EXPECT_EQ(map.current(), 0);
  // The drift is real before the closure...
  EXPECT_GT(run.loop_error_before, 2.0);
  EXPECT_GT(run.map_error_before, 0.5);
  // ... and the relaxed map agrees with the closure and with the true square much better.
  EXPECT_LT(run.loop_error_after, 0.2 * run.loop_error_before)
      << run.loop_error_before << " -> " << run.loop_error_after;
  EXPECT_LT(run.map_error_after, 0.5 * run.map_error_before)
      << run.map_error_before << " -> " << run.map_error_after;
}

TEST(ExperienceMap, RelaxationConvergesMonotonically) {
  ExperienceMap map{ExperienceMapParams{}};
  DriveSquare(&map, -0.003, 0);
  double previous = LoopError(map);
  for (int i = 0; i < 5; ++i) {
    map.Relax(20);
    const double e = LoopError(map);
    EXPECT_LT(e, previous) << "pass " << i;
    previous = e;
  }
}

TEST(ExperienceMap, ZeroCorrectionLeavesTheMap) {
  ExperienceMapParams p;
  p.correction = 0;
  ExperienceMap map(p);
  const SquareRun run = DriveSquare(&map, 0.004, 50);
  EXPECT_DOUBLE_EQ(run.loop_error_after, run.loop_error_before);
}

// The relaxation as it was written before the fixed-point stop: every pass over every link.
void ReferenceRelax(std::vector<Experience>* e, const std::vector<Link>& links, double c, int loops) {
  for (int loop = 0; loop < loops; ++loop) {
    for (const Link& l : links) {
      Experience& a = (*e)[l.from];
      Experience& b = (*e)[l.to];
      const double px = a.x_m + l.distance_m * std::cos(a.th_rad + l.heading_rad);
      const double py = a.y_m + l.distance_m * std::sin(a.th_rad + l.heading_rad);
      const double ex = (b.x_m - px) * c, ey = (b.y_m - py) * c;
      a.x_m += ex;
      a.y_m += ey;
      b.x_m -= ex;
      b.y_m -= ey;
      const double eth = WrapPi(b.th_rad - (a.th_rad + l.facing_rad)) * c;
      a.th_rad = WrapPi(a.th_rad + eth);
      b.th_rad = WrapPi(b.th_rad - eth);
    }
  }
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The square walked with a heading bias (16 experiences, 15 links) and closed by a loop closure
// link back to experience 0: 16 links, far from agreeing.
void ClosedSquare(ExperienceMap* map) {
  map->Create({}, 0);
  for (int i = 1; i < 16; ++i) {
    map->Integrate(1.0, i % 4 == 0 ? ratslam::kPi / 2 + 0.05 : 0.01);
    map->Create({}, i);
  }
  map->Integrate(1.0, ratslam::kPi / 2);
  map->MoveTo(0);
}

void ExpectSamePoses(const ExperienceMap& a, const ExperienceMap& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (int e = 0; e < a.size(); ++e) {
    ASSERT_TRUE(SameBits(a.experience(e).x_m, b.experience(e).x_m)) << what << ", experience " << e;
    ASSERT_TRUE(SameBits(a.experience(e).y_m, b.experience(e).y_m)) << what << ", experience " << e;
    ASSERT_TRUE(SameBits(a.experience(e).th_rad, b.experience(e).th_rad)) << what << ", experience " << e;
  }
}

TEST(ExperienceMap, FixedPointStopKeepsEveryBitAndSkipsSettledPasses) {
  // A square walked with a heading bias, then closed: per frame Relax(10), compared bit for bit
  // with every pass run. An open chain settles (a pass moves nothing) within a few passes of each
  // new experience, and Relax then runs no pass until the next experience or link; a closed loop
  // keeps moving its poses by an ulp or so, so every pass runs (settle_tolerance 0: bitwise only).
  ExperienceMapParams params;
  params.settle_tolerance = 0;
  ExperienceMap map(params);
  std::vector<Experience> reference;
  map.Create({}, 0);
  int frames = 0;
  auto frame = [&] {
    reference = map.experiences();  // the poses the reference starts from
    ReferenceRelax(&reference, map.links(), params.correction, params.loops);
    map.Relax(params.loops);
    ++frames;
    for (int i = 0; i < map.size(); ++i) {
      ASSERT_TRUE(SameBits(map.experience(i).x_m, reference[i].x_m)) << "frame " << frames << " exp " << i;
      ASSERT_TRUE(SameBits(map.experience(i).y_m, reference[i].y_m)) << "frame " << frames << " exp " << i;
      ASSERT_TRUE(SameBits(map.experience(i).th_rad, reference[i].th_rad)) << "frame " << frames << " exp " << i;
    }
  };
  for (int i = 1; i < 16; ++i) {
    map.Integrate(1.0, i % 4 == 0 ? ratslam::kPi / 2 + 0.05 : 0.01);
    map.Create({}, i);
    const int64_t skipped = map.relax_passes_skipped();
    frame();
    EXPECT_GT(map.relax_passes_skipped(), skipped) << "the open chain did not settle, frame " << frames;
    const int64_t run = map.relax_passes();
    frame();  // nothing added since it settled: no pass
    EXPECT_EQ(map.relax_passes(), run);
  }
  map.Integrate(1.0, ratslam::kPi / 2);
  map.MoveTo(0);  // loop closure
  const int64_t skipped = map.relax_passes_skipped();
  for (int k = 0; k < 30; ++k) frame();
  EXPECT_EQ(map.relax_passes_skipped(), skipped) << "the closed square is still converging";
}

TEST(ExperienceMap, SettleToleranceStopsRelaxingUntilTheMapGrows) {
  // The square with its loop closure, relaxed per frame with settle_tolerance 1e-6 beside the
  // same map with 0 (bitwise). Until the tolerant map settles every pass is the bitwise map's,
  // bit for bit; once settled it runs no pass on a frame that adds nothing, however long; an
  // addition wakes it; and the settled poses are within 1e-4 of the bitwise map's after it has
  // relaxed 100 frames more.
  ExperienceMapParams tolerant_params;
  tolerant_params.settle_tolerance = 1e-6;
  ExperienceMapParams bitwise_params;
  bitwise_params.settle_tolerance = 0;
  ExperienceMap tolerant(tolerant_params), bitwise(bitwise_params);
  auto both = [&](auto&& f) { f(tolerant); f(bitwise); };
  both([](ExperienceMap& m) { ClosedSquare(&m); });
  int frames = 0;
  while (true) {  // until the tolerant map settles: the same passes, the same bits
    const int64_t skipped = tolerant.relax_passes_skipped();
    both([](ExperienceMap& m) { m.Relax(10); });
    ++frames;
    ASSERT_LT(frames, 10000) << "never settled";
    if (tolerant.relax_passes_skipped() > skipped) break;
    for (int e = 0; e < tolerant.size(); ++e) {
      ASSERT_TRUE(SameBits(tolerant.experience(e).x_m, bitwise.experience(e).x_m)) << "frame " << frames;
      ASSERT_TRUE(SameBits(tolerant.experience(e).th_rad, bitwise.experience(e).th_rad)) << "frame " << frames;
    }
  }
  const int64_t passes = tolerant.relax_passes();
  const std::vector<Experience> settled = tolerant.experiences();
  for (int k = 0; k < 100; ++k) both([](ExperienceMap& m) { m.Relax(10); });
  EXPECT_EQ(tolerant.relax_passes(), passes) << "a settled map ran passes";
  for (int e = 0; e < tolerant.size(); ++e) {
    EXPECT_TRUE(SameBits(tolerant.experience(e).x_m, settled[e].x_m)) << e;
    EXPECT_NEAR(tolerant.experience(e).x_m, bitwise.experience(e).x_m, 1e-4) << e;
    EXPECT_NEAR(tolerant.experience(e).y_m, bitwise.experience(e).y_m, 1e-4) << e;
    EXPECT_NEAR(tolerant.experience(e).th_rad, bitwise.experience(e).th_rad, 1e-4) << e;
  }
  // Saved and loaded, it stays settled; a new link wakes both copies alike.
  std::stringstream buffer;
  BinaryWriter w(buffer);
  tolerant.Save(w);
  ExperienceMap loaded(tolerant_params);
  BinaryReader r(buffer);
  loaded.Load(r);
  loaded.Relax(10);
  EXPECT_EQ(loaded.relax_passes(), 0) << "the loaded map forgot it had settled";
  for (ExperienceMap* m : {&tolerant, &loaded}) {
    m->Integrate(0.5, 0.1);
    m->MoveTo(5);  // a new link
    m->Relax(10);
  }
  EXPECT_GT(tolerant.relax_passes(), passes);
  for (int e = 0; e < tolerant.size(); ++e) {
    EXPECT_TRUE(SameBits(tolerant.experience(e).x_m, loaded.experience(e).x_m)) << e;
  }
}

TEST(ExperienceMap, LinkBudgetAtOrAboveThePassesChangesNoBit) {
  // 10 passes over 16 links need 160 corrections: a budget of 160 or more never cuts a frame.
  for (int budget : {160, 161, 100000}) {
    ExperienceMapParams limited_params, free_params;
    limited_params.max_link_updates = budget;
    free_params.max_link_updates = 0;
    ExperienceMap limited(limited_params), free(free_params);
    ClosedSquare(&limited);
    ClosedSquare(&free);
    ASSERT_EQ(limited.links().size(), 16u);
    for (int k = 0; k < 50; ++k) {
      limited.Relax(10);
      free.Relax(10);
      ExpectSamePoses(limited, free, "budget " + std::to_string(budget) + ", frame " + std::to_string(k));
    }
    EXPECT_EQ(limited.relax_frames_limited(), 0) << budget;
    EXPECT_EQ(limited.relax_passes(), free.relax_passes()) << budget;
    EXPECT_EQ(limited.relax_passes_skipped(), free.relax_passes_skipped()) << budget;
  }
}

TEST(ExperienceMap, LinkBudgetSpreadsTheSamePassesOverFrames) {
  // A budget of 32 corrections (two passes of 16) against 10 passes a frame: the budgeted map
  // makes the same corrections in the same order, five frames for each unbudgeted one, and a
  // pass cut mid-way goes on from the link it stopped at. Budgets that do not divide a pass
  // (5, 13) reach the same poses once the same number of corrections is made.
  for (int budget : {32, 5, 13}) {
    ExperienceMapParams limited_params, free_params;
    limited_params.max_link_updates = budget;
    limited_params.settle_tolerance = free_params.settle_tolerance = 0;  // every pass runs
    free_params.max_link_updates = 0;
    ExperienceMap limited(limited_params), free(free_params);
    ClosedSquare(&limited);
    ClosedSquare(&free);
    int64_t corrections = 0;
    for (int k = 1; k <= 20; ++k) {
      free.Relax(10);  // 160 corrections
      while (corrections + budget <= 160 * k) {
        limited.Relax(10);
        corrections += budget;
      }
      if (corrections != 160 * k) continue;  // mid-pass: compared at the next common count
      ExpectSamePoses(limited, free, "budget " + std::to_string(budget) + ", frame " + std::to_string(k));
      EXPECT_EQ(limited.relax_passes(), free.relax_passes()) << budget << ", frame " << k;
    }
    EXPECT_EQ(limited.relax_frames_limited(), corrections / budget) << budget;
    EXPECT_EQ(free.relax_frames_limited(), 0);
  }
}

TEST(ExperienceMap, PassCutByTheBudgetResumesAfterSaveAndLoad) {
  // Saved mid-pass (budget 5 of 16 links) and loaded, the map goes on as the one never saved.
  ExperienceMapParams params;
  params.max_link_updates = 5;
  ExperienceMap map(params);
  ClosedSquare(&map);
  for (int k = 0; k < 7; ++k) map.Relax(10);  // 35 corrections: 2 passes and 3 links into the 3rd
  std::stringstream buffer;
  BinaryWriter w(buffer);
  map.Save(w);
  ExperienceMap loaded(params);
  BinaryReader r(buffer);
  loaded.Load(r);
  for (int k = 0; k < 40; ++k) {
    map.Relax(10);
    loaded.Relax(10);
    ExpectSamePoses(map, loaded, "frame " + std::to_string(k));
  }
  EXPECT_EQ(loaded.relax_passes(), map.relax_passes() - 2);  // counters start at the load
}

TEST(ExperienceMap, MapGrownDuringACutPassSettlesOnlyAfterAWholeCleanPass) {
  // Settle tolerance 1e-6, budget 7: a pass spans three frames. An experience and a loop closure
  // added while a pass is half done: that pass cannot settle the map (its start lacks the new
  // poses), and the map settles again later, as the unbudgeted one does.
  ExperienceMapParams params;
  params.settle_tolerance = 1e-6;
  params.max_link_updates = 7;
  ExperienceMap map(params);
  ClosedSquare(&map);
  auto settle = [&map](const char* what) {
    for (int k = 0; k < 200000; ++k) {
      const int64_t skipped = map.relax_passes_skipped();
      map.Relax(10);
      if (map.relax_passes_skipped() > skipped) return;
    }
    FAIL() << "never settled " << what;
  };
  settle("after the loop closure");
  map.Integrate(0.5, 0.1);
  map.Create({}, 16);  // 17 links
  map.Relax(10);       // 7 corrections: mid-pass
  map.Integrate(0.5, 0.1);
  map.MoveTo(3);       // a second loop closure, 18 links, added mid-pass
  const int64_t passes = map.relax_passes();
  map.Relax(10);  // 7 more: 14 of 18
  map.Relax(10);  // the pass ends (4 corrections), the next begins (3)
  EXPECT_EQ(map.relax_passes(), passes + 1);
  const int64_t skipped = map.relax_passes_skipped();
  map.Relax(10);
  EXPECT_EQ(map.relax_passes_skipped(), skipped) << "settled on a pass the map grew during";
  settle("after the second loop closure");
}

TEST(ExperienceMap, SaveLoadRoundTrip) {
  ExperienceMap a{ExperienceMapParams{}};
  DriveSquare(&a, 0.002, 3);
  a.Integrate(0.7, 0.1);
  std::stringstream buffer;
  BinaryWriter w(buffer);
  a.Save(w);
  ExperienceMap b{ExperienceMapParams{}};
  BinaryReader r(buffer);
  b.Load(r);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.links().size(), b.links().size());
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.experience(i).x_m, b.experience(i).x_m);
    EXPECT_EQ(a.experience(i).th_rad, b.experience(i).th_rad);
    EXPECT_EQ(a.experience(i).links, b.experience(i).links);
  }
  double ax, ay, ath, bx, by, bth;
  a.CurrentPose(&ax, &ay, &ath);
  b.CurrentPose(&bx, &by, &bth);
  EXPECT_EQ(ax, bx);
  EXPECT_EQ(ath, bth);
  a.Relax(5);
  b.Relax(5);
  EXPECT_EQ(a.experience(40).x_m, b.experience(40).x_m);
}

}  // namespace
}  // namespace ratslam
