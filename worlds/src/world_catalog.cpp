#include "ratsim/worlds/world_catalog.h"

#include <stdexcept>

#include "catalog_entry.h"

namespace ratsim::worlds {
namespace {

// One line per world: indoor worlds, then outdoor worlds.
const std::vector<CatalogEntry>& Entries() {
  static const std::vector<CatalogEntry> entries = {
      LabEntry(),
      CampusEntry(),
      ParkEntry(),
      SuburbEntry(),
  };
  return entries;
}

const CatalogEntry& Find(const std::string& name) {
  for (const CatalogEntry& e : Entries())
    if (name == e.name) return e;
  std::string known;
  for (const CatalogEntry& e : Entries()) known += (known.empty() ? "" : ", ") + e.name;
  throw std::invalid_argument("unknown world '" + name + "' (known: " + known + ")");
}

void CheckVariant(const CatalogEntry& e, const std::string& variant) {
  if (variant.empty()) return;
  for (const std::string& v : e.variants)
    if (v == variant) return;
  throw std::invalid_argument("world '" + e.name + "' has no variant '" + variant + "'");
}

}  // namespace

std::vector<std::string> WorldNames() {
  std::vector<std::string> names;
  for (const CatalogEntry& e : Entries()) names.push_back(e.name);
  return names;
}

std::string WorldMjcf(const std::string& name, std::uint64_t seed,
                      const std::filesystem::path& asset_dir) {
  return WorldMjcf(name, seed, asset_dir, WorldOptions{});
}

std::string WorldMjcf(const std::string& name, std::uint64_t seed,
                      const std::filesystem::path& asset_dir, const WorldOptions& options) {
  const CatalogEntry& e = Find(name);
  CheckVariant(e, options.variant);
  return e.mjcf(seed, asset_dir, options);
}

std::vector<std::string> WorldVariants(const std::string& name) { return Find(name).variants; }

void FinishWorld(sim::World& world, const std::string& name, std::uint64_t seed) {
  const CatalogEntry& e = Find(name);
  if (e.finish) e.finish(world, seed);
}

void UploadHeightFields(const sim::World& world, sim::Renderer& renderer) {
  for (int i = 0; i < world.model()->nhfield; ++i) renderer.UploadHeightField(world, i);
}

sim::World LoadWorld(const std::string& name, std::uint64_t seed,
                     const std::filesystem::path& asset_dir, const WorldOptions& options) {
  sim::World world = sim::World::FromString(WorldMjcf(name, seed, asset_dir, options), name + ".xml");
  FinishWorld(world, name, seed);
  return world;
}

std::vector<std::string> WorldRouteNames(const std::string& name) { return Find(name).routes; }

WorldRoute WorldRouteOf(const std::string& name) {
  const CatalogEntry& e = Find(name);
  return e.route(e.routes.empty() ? std::string() : e.routes.front());
}

WorldRoute WorldRouteOf(const std::string& name, const std::string& route) {
  const CatalogEntry& e = Find(name);
  for (const std::string& r : e.routes)
    if (r == route) return e.route(route);
  throw std::invalid_argument("world '" + name + "' has no route '" + route + "'");
}

}  // namespace ratsim::worlds
