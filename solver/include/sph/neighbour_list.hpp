#pragma once
// Verlet neighbour list over a cell grid: for each particle, the others within radius + skin at
// the time of the last build that come after it in grid order (each pair once; full() has both
// ways). It stays valid while no two particles can have come within `radius` unseen, that is
// while no pair's distance can have shrunk by the skin since the build (Rule), and no particle
// has been dropped; update() rebuilds only then. The pair loops then walk a short list that is
// mostly within range instead of nine cells that mostly are not.
#include "sph/neighbour_grid.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace sph {

/// A growable array of list entries that grows and shrinks without writing its new room. A
/// large buffer is a mapping of its own (on Linux; elsewhere realloc's), which keeps its pages
/// when it grows or moves (mremap: no copy), so only the room a search writes is touched. A
/// std::vector given back and taken anew, as the list's buffers were, started each grown buffer
/// on fresh pages and wrote all of them as zeros: at 10 k fluid particles on two threads about 0.5
/// ms of page faults each time a buffer grew, in one build of six.
class EntryBuffer {
public:
    EntryBuffer() = default;
    EntryBuffer(EntryBuffer&& o) noexcept { swap(o); }
    EntryBuffer& operator=(EntryBuffer&& o) noexcept {
        EntryBuffer(std::move(o)).swap(*this);
        return *this;
    }
    EntryBuffer(const EntryBuffer&) = delete;
    EntryBuffer& operator=(const EntryBuffer&) = delete;
    ~EntryBuffer();

    std::uint32_t* data() { return data_; }
    const std::uint32_t* data() const { return data_; }
    std::size_t size() const { return size_; }
    std::size_t capacity() const { return capacity_; }
    /// Room for exactly `n` entries, the first min(size(), n) kept (size() at most n). Throws
    /// std::bad_alloc when there is no memory for it; the buffer is then as it was.
    void reallocate(std::size_t n);
    /// size() n: entries beyond the old size are not written; room is made (reallocate) when n
    /// is beyond capacity().
    void resize(std::size_t n) {
        if (n > capacity_)
            reallocate(n);
        size_ = n;
    }
    /// `count` entries of value v after the last (room made as resize()).
    void append(std::size_t count, std::uint32_t v) {
        const std::size_t at = size_;
        resize(size_ + count);
        for (std::size_t k = at; k < size_; ++k)
            data_[k] = v;
    }
    void swap(EntryBuffer& o) noexcept {
        std::swap(data_, o.data_);
        std::swap(size_, o.size_);
        std::swap(capacity_, o.capacity_);
    }

private:
    std::uint32_t* data_ = nullptr;
    std::size_t size_ = 0, capacity_ = 0;
};

/// One run of a grid search (candidates [begin, end) of the grid's order, at positions xs, ys):
/// writes from out[c] on, in order, the particles sorted[k] within reach (squared distance below
/// reach2) other than `self` (a value no particle has, e.g. UINT32_MAX, keeps them all), and
/// returns the new count. It may write up to kSearchOverwrite entries past the returned count
/// (the rejected candidates' slots, overwritten by the next write). `form` chooses how: one
/// candidate at a time, four (AVX2) or eight (AVX-512) to a vector, or (Widest, the default)
/// the widest the CPU has; the list is the same (the test is the same arithmetic, element by
/// element). A form the CPU lacks (canSearchWith) runs one candidate at a time.
inline constexpr std::size_t kSearchOverwrite = 4;
enum class SearchForm { Scalar, Avx2, Avx512, Widest };
bool canSearchWith(SearchForm form);
std::size_t searchRun(double xi, double yi, std::uint32_t self, const double* xs, const double* ys,
                      const std::uint32_t* sorted, std::uint32_t begin, std::uint32_t end,
                      double reach2, std::uint32_t* out, std::size_t c,
                      SearchForm form = SearchForm::Widest);

class NeighbourList {
public:
    NeighbourList() = default;
    // first_ points into parts_: a copy would point into the original's buffers. A move keeps
    // the buffers (and so the pointers) valid.
    NeighbourList(const NeighbourList&) = delete;
    NeighbourList& operator=(const NeighbourList&) = delete;
    NeighbourList(NeighbourList&&) = default;
    NeighbourList& operator=(NeighbourList&&) = default;

    /// Makes the list valid for the current positions; returns true when it was rebuilt.
    /// `skip[i] != 0` leaves particle i out (as a neighbour and as a centre); `skipped` is how
    /// many are, so a change of it forces a rebuild.
    bool update(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
                std::size_t skipped, double radius, double skin, const Bounds& box);
    /// Whether update() would rebuild: no valid list, other settings or skipped count, or
    /// motion since the last build that the rule does not allow.
    bool stale(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
               std::size_t skipped, double radius, double skin) const;
    /// What particles have moved since the build: the largest squared displacement (a NaN's
    /// as 0) and the bounding box of the displacements (NaNs left out; xlo > xhi: none), of
    /// the particles in the grid and not skipped now. Ranges' values combine by add(): maxima
    /// and minima, the same whatever the ranges.
    struct Displacements {
        double moved2 = 0;
        double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
        void add(const Displacements& o);
    };
    /// stale() given `moved`, the Displacements of every particle at these positions (add() of
    /// moved() over ranges that cover them), which stale() would otherwise sweep the particles
    /// for. Under Rule::Relative it also decides from the bounding box alone where that settles
    /// it: two displacements differ by at most the box's diagonal, and each is within its
    /// corners' reach of zero, so when both are within the skin no pair nor fixed point can have
    /// closed by it (the cell by cell test would say the same, at the price of a sweep).
    bool stale(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
               std::size_t skipped, double radius, double skin, const Displacements& moved) const;
    /// Whether moved() can be taken: a valid list of particles renumbered into its grid's
    /// order (ranks() empty), so that a particle's place is its index.
    bool movedInPlace() const { return valid_ && rank_.empty(); }
    /// The Displacements since the build of the particles [begin, end), for a caller that
    /// sweeps the particles anyway (the integrator's stage): movedInPlace() lists only.
    Displacements moved(std::size_t begin, std::size_t end, const double* x, const double* y,
                        const std::uint8_t* skip) const;

    /// The motion a list allows before it is stale. A pair that is not in the list was more
    /// than radius + skin apart at the build, so it can be within radius now only if the two
    /// particles' displacements since differ by more than the skin.
    enum class Rule {
        /// Every particle within skin / 2 of where the build found it (the default). Holds
        /// also for pairs with points that move on their own by up to skin / 2 (moving walls).
        Absolute,
        /// Displacements that differ by at most the skin wherever a pair could close up, taken
        /// cell by cell of the build's grid (cells radius + skin wide): the bounding boxes of
        /// the displacements in two cells at most two cells apart, along one axis for cells two
        /// apart along it (two particles in cells three or more apart were two cells apart, and
        /// need more than radius + 2 skin); each fixed point's (setFixedPoints) neighbourhood of
        /// two cells, every displacement in it within the skin (along one axis as before). The
        /// same answer on any team. In a flow that moves as a whole more than it deforms (a surge,
        /// a sloshing tank), the list lives several times as long as under Absolute.
        Relative,
    };
    void setRule(Rule rule) { rule_ = rule; }
    Rule rule() const { return rule_; }
    /// Points that never move and that a caller pairs with the particles within radius + skin
    /// at each build (static wall particles): under Rule::Relative the particles near them must
    /// each stay within the skin of where the build found them. Kept for every later build;
    /// empty (the default): none.
    void setFixedPoints(const std::vector<double>& x, const std::vector<double>& y);
    /// The order a build at these positions would visit the particles in, with the particles of
    /// a cell ordered by key[i] (distinct values, e.g. ids), then the skipped ones by key:
    /// order[k] is the particle that comes k-th. A caller that renumbers its particles so (new
    /// index k for particle order[k]) before it builds gets a grid order that is the index
    /// order, sorted()[k] = k. Uses the list's grid: the list is invalid until the next build,
    /// which must be given these particles renumbered so (or, when the order is the identity,
    /// as they are), and which then takes the grid as it stands (NeighbourGrid::renumbered)
    /// instead of sorting them again. That build checks it was given them so: the positions at
    /// kOrderChecks places spread over the order, and the reach and box, must be gridOrder's
    /// (bit for bit), else it throws sph::Error (a caller that skipped the renumbering).
    void gridOrder(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
                   double radius, double skin, const Bounds& box, const std::uint32_t* key,
                   std::vector<std::uint32_t>& order);

    /// Entries past the end of a list that may be read: list(i)[count(i) .. count(i) +
    /// kListPadding) are valid particle indices (the next particle's list, or the particle
    /// setPadding names, 0 unless set), so a vector loop may run a whole vector past the end
    /// and ignore what it read there.
    static constexpr std::size_t kListPadding = 16;
    /// The particle the padding after the last list of a build names. A caller that renumbers
    /// its particles names the same one whatever their order: the loop that ignores what it
    /// read there still computes with it, and a non-finite value there would spread (0 NaN is
    /// NaN) to whichever particles end a buffer.
    void setPadding(std::uint32_t i) { pad_ = i; }
    std::uint32_t padding() const { return pad_; }
    /// Particle i's forward neighbours, list(i)[0 .. count(i)): those after it in the grid's
    /// order, in that order. Each pair is in the list of whichever of the two comes first; a
    /// forward neighbour lies in i's row of cells or the next (grid().rowBegin).
    const std::uint32_t* list(std::size_t i) const { return first_[i]; }
    std::size_t count(std::size_t i) const { return count_[i]; }
    /// The entries of all forward lists at the last build: each pair within reach once.
    std::size_t entries() const {
        std::size_t sum = 0;
        for (std::size_t i = 0; i < (valid_ ? n_ : 0); ++i)
            sum += count_[i];
        return sum;
    }
    /// Each particle's place in the grid's order at the last build: grid().sorted()[ranks()[i]]
    /// = i for a particle in the grid, 0 for a skipped one. Empty after a build of particles
    /// renumbered into gridOrder's order, where a particle's place is its index.
    const std::vector<std::uint32_t>& ranks() const { return rank_; }

    /// Every particle's neighbours both ways: those before it in the grid's order, then its
    /// forward ones, each in the grid's order (the list a search of the 3x3 cells gives).
    class Full {
    public:
        template <class F> void forEach(std::size_t i, F&& f) const {
            for (std::size_t k = begin_[i]; k < begin_[i + 1]; ++k)
                f(static_cast<std::size_t>(entries_[k]));
        }
        std::size_t count(std::size_t i) const { return begin_[i + 1] - begin_[i]; }

    private:
        friend class NeighbourList;
        std::vector<std::size_t> begin_;
        std::vector<std::uint32_t> entries_;
    };
    /// The full lists, made from the forward ones at the first call after a build (twice the
    /// entries: only the passes that need them, Shepard and shifting, pay for them). Not to be
    /// called from threads running at once.
    const Full& full() const;

    /// The grid of the last build (cells radius + skin wide), its particles at the build's
    /// positions (gridX(), gridY()).
    const NeighbourGrid& grid() const { return grid_; }
    /// radius + skin of the last build: the distance its lists hold every pair within.
    double reach() const { return radius_ + skin_; }
    /// The positions at the last build in the grid's order: gridX()[k] = x[grid().sorted()[k]]
    /// then (searches of the grid read them as runs of consecutive values).
    const std::vector<double>& gridX() const { return xs_; }
    const std::vector<double>& gridY() const { return ys_; }
    std::size_t builds() const { return builds_; }
    /// List entries the buffers hold room for (their capacity; 4 bytes each): the entries of
    /// all forward lists, plus the padding, plus the slack kept for the next build (the full
    /// lists not counted).
    std::size_t heldEntries() const {
        std::size_t held = 0;
        for (const auto& part : parts_)
            held += part.capacity();
        return held;
    }

    /// What the list was built from: with it, restore() makes the same list again (a bitwise
    /// resume from a checkpoint needs the same neighbour order, not just a valid list).
    struct State {
        std::vector<double> x0, y0;     ///< positions at the last build (0 where skipped)
        std::vector<std::uint8_t> skip; ///< skip flags at the last build (empty: none)
        std::size_t skipped = 0;
        bool valid = false;
    };
    State state() const;
    /// Rebuilds from `st` (radius, skin and box as update() takes them).
    void restore(const State& st, double radius, double skin, const Bounds& box);

    /// Work a caller runs on the build's team, so that a rebuild starts one team for it all:
    /// `ranges(begin, end)` on each thread's range of particles before its searches (the range
    /// element-wise loops take, forRanges'), `after(gx, gy)` on each thread after its own lists
    /// are made, with the build positions in the grid's order (gridX(), gridY() once the build
    /// has returned; other threads may still be searching, and reach() and the lists are the
    /// last build's until it returns). Either may be empty.
    struct TeamWork {
        std::function<void(std::size_t, std::size_t)> ranges;
        std::function<void(const double*, const double*)> after;
    };
    /// Builds the list from scratch for these positions (update() calls it when the list is
    /// out of date); the arguments are update()'s, and `work` run on its team (may be null).
    void build(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
               std::size_t skipped, double radius, double skin, const Bounds& box,
               const TeamWork* work = nullptr);

private:
    NeighbourGrid grid_;
    /// The lists live in one buffer per building thread (each holds a contiguous range of
    /// particles); particle i's are first_[i][0 .. count_[i]). No copy into one array: the
    /// buffers are the list, so it costs its entries once (4 bytes each) plus 16 per particle.
    std::vector<EntryBuffer> parts_;
    std::vector<const std::uint32_t*> first_;
    std::vector<std::uint32_t> count_;
    /// The particles' places in the grid's order at the last build (rank_[sorted()[k]] = k);
    /// empty after a build of particles renumbered into gridOrder's order (a place is then the
    /// particle's index).
    std::vector<std::uint32_t> rank_;
    /// The positions at the last build, in grid order (xs_[k] = x[grid_.sorted()[k]]): the
    /// build's searches read them as runs of consecutive values, and update() compares them
    /// with the current positions.
    std::vector<double> xs_, ys_;
    std::vector<std::uint8_t> skip0_;
    std::size_t n_ = 0, skipped_ = 0, builds_ = 0;
    std::uint32_t pad_ = 0;
    /// gridOrder has sorted n_ordered_ particles into grid_ for the next build (0: none).
    std::size_t n_ordered_ = 0;
    /// What gridOrder sorted, for the next build's check that it was given the particles
    /// renumbered: a place of the order and the position of the particle it put there, at
    /// kOrderChecks places from the first to the last; the reach and box of that grid.
    struct OrderCheck {
        std::size_t place;
        double x, y;
    };
    static constexpr std::size_t kOrderChecks = 16;
    std::vector<OrderCheck> order_checks_;
    double ordered_reach_ = 0;
    Bounds ordered_box_;
    void checkRenumbered(const double* x, const double* y, std::size_t n, double reach,
                         const Bounds& box) const;
    double radius_ = 0, skin_ = 0;
    bool valid_ = false;
    Rule rule_ = Rule::Absolute;
    /// The fixed points; for each cell of the grid, how far from the cells holding them it is
    /// (a bit for each way it can be: next to one or in one, two apart along x, along y or along
    /// both; 0: farther), made at the builds, and the grid they were made for (a run's grids all
    /// have one geometry; cleared when the points change). Empty: no fixed points.
    std::vector<double> fixed_x_, fixed_y_;
    std::vector<std::uint8_t> near_fixed_;
    NeighbourGrid::Geometry marked_for_{};
    void markFixed();
    /// The Displacements since the build of the particles in the grid and not skipped now (NaN
    /// displacements left out: the guards report them), on a team.
    Displacements displacements(const double* x, const double* y, const std::uint8_t* skip) const;
    /// Rule::Relative's cell by cell test (stale() makes the others).
    bool staleRelative(const double* x, const double* y, double skin) const;
    mutable Full full_;
    mutable bool full_valid_ = false;
};

/// How the fluid pair loop's team shares each phase's rows of a list's grid (even rows, then odd
/// ones): thread t of nt takes the rows of parity p in [start(p, t, nt), start(p, t + 1, nt)),
/// contiguous shares about equal in the rows' cost, each boundary at the row that brings the
/// shares' cost nearest to its even part. A row's cost is the time its task took, halved towards
/// each new time (a row's work moves with the flow); on a new grid, its list entries and
/// particles. The times are needed because a particle does not cost the same everywhere: the
/// dense rows below have more pairs a particle than those near the surface. Carried by the rate
/// evaluator from one evaluation to the next. Which thread takes a row changes no result: the
/// costs move the shares, never the sums.
class PairRowShares {
public:
    /// Before a team: the shares of `list`'s rows from their costs.
    void prepare(const NeighbourList& list);
    int start(int phase, std::size_t t, std::size_t nt) const;
    /// The rows of the grid prepare() was given.
    int rows() const { return static_cast<int>(prefix_[0].size()) - 1; }
    /// Row r's task took `seconds`; each row is timed by the one thread that ran it, after
    /// prepare().
    void timed(int r, double seconds) {
        double& c = cost_[static_cast<std::size_t>(r)];
        c = 0.5 * (c + seconds);
    }

private:
    NeighbourGrid::Geometry geometry_{}; ///< the grid cost_ is for (none at first)
    std::vector<double> cost_;
    /// prefix_[p][r]: the cost of the rows q < r of parity p.
    std::vector<double> prefix_[2];
    /// The row of `phase`'s parity whose cost before it in that phase is nearest `target`.
    int nearest(int phase, double target) const;
};

} // namespace sph
