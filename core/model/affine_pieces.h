// The decoder's head, z → Dense → ReLU → Dense (dropout is the identity at inference), is
// piecewise affine in z: for one pattern of active hidden units it is y = A z + c. AffinePieces
// stores A and c for the patterns a caller meets, so a row costs (latent + 1) multiply-adds per
// output instead of `hidden` (5 against 256 in the thesis VAE). A gd-length plan meets few
// patterns over thousands of decoded rows, so the table pays for itself there. Points spread over
// the latent space would each need a new entry, so only callers that decode nearby points use it
// (Vae::decode_cached).
//
// A new entry is derived from the nearest one (adding the rank-1 terms of the units that
// differ) or summed from the weights. Either way y is the head's output up to rounding (the
// tests hold it within 1e-5 relative), though the last bits depend on which entries came
// before: the same sequence of calls gives the same numbers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

namespace lm {

struct AffineHead {
    const float* w1;   // hidden x latent, row-major (the first Dense's weight)
    const float* b1;   // hidden
    const float* w2t;  // hidden x units, row-major (the second Dense's weight, transposed)
    const float* b2;   // units
    int latent, hidden, units;
};

class AffinePieces {
  public:
    // requires: capacity >= the rows of any one call (entries of a call are never evicted by it).
    explicit AffinePieces(int capacity);

    // y.row(r) = head(z.row(r)), where active is n x hidden with active[r*hidden + k] != 0 when
    // hidden unit k of row r is > 0; rectified, max(0, head(z.row(r))) (the ReLU after the
    // head, in the same pass). Adds the missing patterns, evicting the least recently used.
    // z: n x latent, y: n x units, row-major.
    void forward(const AffineHead& head, int n, const float* z, const std::uint8_t* active,
                 float* y, bool rectified = false);
    // dz.row(r) = A_r^T dy.row(r), for row r's pattern given by active_rows[r] (hidden bytes);
    // with output_rows, dy.row(r) is taken as 0 where output_rows[r] (units bytes) is 0 (the
    // backward pass of that ReLU).
    // ensures: false, and nothing written, when some row's pattern is not in the table.
    bool backward(const AffineHead& head, int n, const std::uint8_t* const* active_rows,
                  const float* dy, float* dz, const std::uint8_t* const* output_rows = nullptr);

    void clear();
    int size() const { return static_cast<int>(entries_.size()); }

  private:
    struct Entry {
        std::vector<std::uint64_t> key;  // one bit per hidden unit
        float* affine = nullptr;         // (latent + 1) x units in the arena: rows of A^T, then c
        std::uint64_t used = 0;          // call number of its latest use
        int flips = 0;                   // rank-1 updates since it was summed from the weights
    };
    // A new pattern starts from the nearest entry when at most k_max_flips units differ, as
    // long as the entry's chain of updates stays within k_max_drift (rounding accumulates);
    // else it is summed from the weights (an update costs (latent + 1) × outputs multiply-adds
    // per differing unit, the sum that many per active unit).
    static constexpr int k_max_flips = 32, k_max_drift = 512;
    static int distance(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b);
    void derive(const AffineHead& head, Entry& out, const Entry& parent);
    std::vector<std::uint64_t> key_of(const AffineHead& head, const std::uint8_t* active) const;
    int find(const std::vector<std::uint64_t>& key) const;  // -1 when absent
    void fill(const AffineHead& head, Entry& entry);
    int add(const AffineHead& head, std::vector<std::uint64_t> key, std::uint64_t call);

    void allocate(std::size_t entry_floats);
    struct Free {
        void operator()(float* p) const { std::free(p); }
    };

    int capacity_;
    std::uint64_t calls_ = 0;
    std::vector<Entry> entries_;
    std::unique_ptr<float[], Free> arena_;  // capacity_ entries, allocated by the first forward
    std::size_t entry_floats_ = 0;
};

}  // namespace lm
