// World: everything that evolves in a DEM simulation (particles, boundary bodies, contact
// history, neighbour lists) and the velocity-Verlet step, in the stage order of LIGGGHTS
// `run_style verlet` + `fix nve/sphere` (docs/physics.md Sec. 3). One step:
//   1. kick + drift   v += h F/m, x += dt v (and the partner records)   integrate_stage.cpp
//   2. move bodies    each body advances with its motion (free bodies:  world.cpp
//                     first half kick, then drift; motion.hpp)
//   3. rebuild        lists with skin, when something moved skin/2      neighbor_stage.cpp
//   4. pair contacts  Hertz–Mindlin per touching pair, summed in blocks pair_stage.cpp
//   5. boundary       grain–wall and grain–intruder contacts            boundary_stage.cpp
//                     (then free bodies' second half kick)              world.cpp
//   6. reduce + kick  cross-block and boundary shares, v += h F/m       integrate_stage.cpp
// Which thread runs which particles: block_schedule.hpp. Checkpoints: checkpoint.cpp.
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <utility>
#include <vector>

#include "intrude/boundary/body.hpp"
#include "intrude/contact/batch_gather.hpp"
#include "intrude/contact/hertz_batch.hpp"
#include "intrude/core/constants.hpp"
#include "intrude/core/material.hpp"
#include "intrude/core/particles.hpp"
#include "intrude/neighbor/cell_grid.hpp"
#include "intrude/neighbor/pair_list.hpp"
#include "intrude/neighbor/periodic_images.hpp"
#include "intrude/sim/block_schedule.hpp"
#include "intrude/sim/thread_governor.hpp"

namespace intrude {

struct WorldSettings {
  double timestep = kPaperTimestep;   // s
  Vec3 gravity{0.0, 0.0, -kGravity};  // m/s^2
  double skin = 0.0;                  // Verlet skin, m (0: 0.25 * smallest diameter, set at setup)
  int sort_every_rebuilds = 20;       // spatial sort of particle slots every N rebuilds (0: never)
  // Split the candidates and fill the contact batches eight pairs at a time from whole records
  // (contact/batch_gather.hpp) when the CPU has AVX2 or AVX-512 (the batches only when all
  // grains share a material). Results are the same either way (bit for bit); off is for tests
  // and measurements.
  bool vector_gather = true;
  // Periodic box [0, period) along each direction with a component > 0 (0: not periodic),
  // by images of the grains near its faces (neighbor/periodic_images.hpp). A period must be
  // more than twice the interaction range 2 r_max + skin. Periodic worlds are not
  // checkpointed (save/load refuse them).
  Vec3 period{};
  // Choose each step's number of threads from measured speed, at most omp_get_max_threads()
  // (thread_governor.hpp): on a machine shared with other busy processes, fewer threads can be
  // faster. Results are the same either way; off holds the team at omp_get_max_threads().
  bool adapt_threads = true;
};

// Wall-clock seconds spent per stage, accumulated (the LIGGGHTS Pair/Neigh/Modify breakdown).
struct StageTimes {
  double neighbor = 0.0;  // grid, lists, sorting, history transfer
  double pair = 0.0;      // particle-particle contacts (kernel, in-block reduction)
  double boundary = 0.0;  // wall and intruder contacts
  // Kicks and drift, and the reduction that adds the cross-block and boundary shares before
  // the second half kick.
  double integrate = 0.0;
};

class World {
 public:
  Particles particles;
  MaterialTable materials;
  std::vector<Body> bodies;
  WorldSettings settings;
  // Keep the force on i of every touching pair at each force pass (pair_force). Off saves a
  // store per contact when nothing will look at them; the intrusion turns it on for the steps
  // that end at a snapshot depth.
  bool record_pair_forces = true;

  // Builds lists and computes the initial forces; call once before stepping (and after any
  // change of particles or bodies made from outside).
  void setup();
  // One velocity-Verlet step. With finish = false its second half kick is left for the next
  // step, which does it in the same pass as its own first half kick (the same operations in
  // the same order: identical results, one pass over the particles less). Until a finished step
  // or finish_step(), the particle velocities are half a step behind: only for loops that read
  // nothing but the time and the body forces in between. save(), state_checksum() and
  // kinetic_energy() refuse a pending kick.
  void step(bool finish = true);
  void finish_step();
  bool kick_pending() const { return pending_.kick; }
  // Adds a body to a running world (e.g. intruders placed above a loaded bed); the lists are
  // rebuilt at once and contact history is kept.
  void add_body(Body body);
  void run(std::uint64_t steps) {  // ends with a finished step
    for (std::uint64_t s = 0; s < steps; ++s) step(s + 1 == steps);
  }

  double time() const { return time_; }
  std::uint64_t steps_done() const { return steps_; }
  std::uint64_t rebuilds() const { return rebuilds_; }
  const PairList& pair_list() const { return pairs_; }
  const BoundaryList& boundary_list() const { return boundary_; }
  // The images of a periodic world at the last rebuild (pair partners >= particles.size() are
  // images: image g is partner particles.size() + g).
  const PeriodicImages& images() const { return images_; }
  // Sets the tangential spring of the pair of slots i and j, oriented from i to j (false if
  // they are not a pair of the current list), or of particle p's contact with body b. For
  // states assembled from other worlds (bed replication): call setup() afterwards so that the
  // forces include them.
  bool set_spring(std::uint32_t i, std::uint32_t j, const Vec3& spring);
  bool set_boundary_spring(std::uint32_t p, std::uint32_t b, const Vec3& spring);
  const StageTimes& stage_times() const { return times_; }
  // The team sizes the steps ran on (settings.adapt_threads).
  const ThreadGovernor& thread_governor() const { return governor_; }
  // Force on the first particle of pair k (list order) from the last force pass that recorded
  // them (record_pair_forces); zero for pairs that were apart then.
  Vec3 pair_force(std::size_t k) const { return contact_force_[k]; }
  const std::vector<Vec3>& boundary_forces() const { return boundary_force_; }

  double kinetic_energy() const;  // translational + rotational, J (fixed summation order)
  // Which blocks of the contact loop each thread runs: thread t runs [split[t], split[t+1])
  // (split.front() = 0, split.back() = the block count). Set by the World itself from the
  // threads' measured speed; settable for tests and measurements. Results never depend on it.
  const std::vector<std::size_t>& block_split() const { return schedule_.split(); }
  void set_block_split(std::vector<std::size_t> split) { schedule_.set_split(std::move(split)); }
  // Bytes held by the state, lists, contact history and per-contact buffers (vector capacities).
  std::size_t memory_bytes() const;
  std::uint64_t state_checksum() const;  // FNV-1a over every evolving array

  // Binary checkpoint of the full state (particles, bodies, time, lists with contact history);
  // a run restored from it continues bit for bit as if it had not stopped.
  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  // What an unfinished step (step(false)) leaves to the next kick: the second half kick and,
  // before it, the reduction's additions (what each particle receives from outside its block).
  struct PendingWork {
    bool kick = false;
    bool additions = false;  // only with kick, only in worlds without images
    double half_dt = 0.0;
  };

  // Stages of the step, in order (see the top of this file).
  double kick_drift(double half_dt, double dt);  // returns the largest squared displacement
  double move_bodies(double dt);                 // returns the largest body move since a rebuild
  void rebuild();
  void force_pass(double spring_dt, double kick_half_dt, bool defer_reduction = false);
  void pair_stage(double spring_dt);
  void boundary_stage(double spring_dt);
  // The reduction over the blocks: with `additions`, what each particle receives besides its
  // own block's contacts; then, if half_dt != 0, the half kick.
  void reduce_kick(bool additions, double half_dt);
  template <bool kImages>
  void reduce_kick_pass(bool additions, double half_dt);
  // Adds to f and t what particle i receives besides its own block's contacts: the entries of
  // its reverse list from earlier blocks, then (periodic worlds) those of its images, then its
  // wall and rod contacts, in that fixed order; false when there is nothing to add.
  template <bool kImages>
  bool add_outside_block(std::size_t i, std::uint32_t own_block_pairs, Vec3& f, Vec3& t) const;

  // Partner records (shape_, motion_) the contact kernels read.
  void size_records();
  void pack(std::size_t i);  // from the particle arrays
  void pack(std::size_t i, const Vec3& x, const Vec3& v, const Vec3& w);  // from held values
  void pack_images();     // the image records from their owners' (after the owners')
  void ensure_records();  // packs all records unless the kick and drift just did

  // What rebuilds and loads derive from the lists: boundary_offset_, pair_owner_,
  // single_material_.
  void index_lists();
  // World::load: the loaded lists' indices in range and the state finite (else throws).
  void check_loaded_lists() const;
  void build_boundary_list(BoundaryList& out) const;
  void require_finished(const char* what) const;
  // Checks and starts a body's motion and prepares its shape's queries (a mesh's index).
  void start_body(Body& b) const;

  // Step control.
  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  std::uint64_t rebuilds_ = 0;
  bool ready_ = false;            // setup() has run
  bool records_current_ = false;  // shape_ and motion_ hold the current state
  PendingWork pending_;
  BlockSchedule schedule_;
  ThreadGovernor governor_;
  StageTimes times_;

  // Hot data of the contact loop: per grain, what the kernel reads of a partner, packed
  // (refreshed every force pass), and the per-thread contact batches.
  std::vector<GrainShape> shape_;
  std::vector<GrainMotion> motion_;
  std::vector<HertzBatch> batches_;            // one contact batch per OpenMP thread (reused)
  std::vector<WallBatch> wall_batches_;        // the same for wall and rod contacts
  std::vector<std::uint8_t> translates_only_;  // per body, set by each boundary stage
  bool single_material_ = false;               // all particles share one material (index_lists)

  // Neighbour search and lists.
  CellGrid grid_;
  PairList pairs_;
  PairList spare_pairs_;  // the list before last: its buffers are reused by the next build
  PairListScratch pair_scratch_;
  PeriodicImages images_;              // periodic worlds: the images of the current list
  std::vector<Vec3> position_images_;  // working memory of rebuild: grains, then images
  std::vector<double> radius_images_;
  BoundaryList boundary_;
  mutable std::vector<std::uint8_t> boundary_flags_;  // working memory of build_boundary_list
  // Particle i's entries in boundary_ are [boundary_offset_[i], boundary_offset_[i + 1]).
  std::vector<std::uint32_t> boundary_offset_;
  std::vector<std::uint32_t> pair_owner_;  // per pair k: its first particle i (index_lists)
  std::vector<Vec3> position_at_build_;

  // Per-contact results of the last force pass.
  std::vector<Vec3> contact_force_;  // per pair k: the force on i (zero when apart)
  // Per pair, in the order of the reverse list (entry reverse_slot[k] for pair k): force on i
  // and torque on j of the pairs whose partner is in a later block of the contact loop.
  std::vector<Vec3> cross_force_, cross_torque_j_;
  std::vector<std::uint8_t> touched_;  // per pair: touching at the last force pass (or unknown)
  std::vector<Vec3> boundary_force_, boundary_torque_, boundary_body_torque_;
};

}  // namespace intrude
