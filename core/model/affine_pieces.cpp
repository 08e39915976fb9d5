#include "core/model/affine_pieces.h"

#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cstdlib>

#include "core/common/error.h"

namespace lm {

namespace {

// f(begin, end) over blocks of `block` outputs, the blocks shared among the threads.
template <class F>
void for_output_blocks(int units, int block, F f) {
    const int blocks = (units + block - 1) / block;
#pragma omp parallel for schedule(static)
    for (int b = 0; b < blocks; ++b) f(b * block, std::min(units, b * block + block));
}

// The factor of w2t row k in row d of an entry: w1[k][d] for A^T, b1[k] for c (d = latent).
float coefficient(const AffineHead& head, int k, int d) {
    return d < head.latent ? head.w1[static_cast<std::size_t>(k) * head.latent + d] : head.b1[k];
}

}  // namespace

AffinePieces::AffinePieces(int capacity) : capacity_(capacity) {
    LM_CHECK(capacity > 0, "AffinePieces: capacity must be positive");
}

void AffinePieces::clear() {
    entries_.clear();
}

// One block for every entry, in 2 MB pages where the kernel offers them (THP "madvise"): in
// 4 KB pages the table costs a page fault, and a zeroed page, every 4 KB of a plan.
void AffinePieces::allocate(std::size_t entry_floats) {
    constexpr std::size_t huge_page = std::size_t{2} << 20;
    entry_floats_ = entry_floats;
    std::size_t bytes = static_cast<std::size_t>(capacity_) * entry_floats * sizeof(float);
    bytes = (bytes + huge_page - 1) / huge_page * huge_page;
    arena_.reset(static_cast<float*>(std::aligned_alloc(huge_page, bytes)));
    LM_CHECK(arena_ != nullptr, "AffinePieces: out of memory");
    madvise(arena_.get(), bytes, MADV_HUGEPAGE);  // a hint: without it, 4 KB pages work the same
}

std::vector<std::uint64_t> AffinePieces::key_of(const AffineHead& head,
                                                const std::uint8_t* active) const {
    std::vector<std::uint64_t> key((head.hidden + 63) / 64, 0);
    for (int k = 0; k < head.hidden; ++k)
        if (active[k]) key[k / 64] |= std::uint64_t{1} << (k % 64);
    return key;
}

int AffinePieces::find(const std::vector<std::uint64_t>& key) const {
    for (std::size_t e = 0; e < entries_.size(); ++e)
        if (entries_[e].key == key) return static_cast<int>(e);
    return -1;
}

// A^T row d = Σ_k w1[k][d] · w2t[k] and c = Σ_k b1[k] · w2t[k] + b2, over the active k in
// ascending order. Each output's sum has one fixed order whatever the block or thread.
void AffinePieces::fill(const AffineHead& head, Entry& entry) {
    const int rows = head.latent + 1, units = head.units;
    std::fill(entry.affine, entry.affine + entry_floats_, 0.f);
    entry.flips = 0;
    for_output_blocks(units, 512, [&](int begin, int end) {
        for (int k = 0; k < head.hidden; ++k) {
            if (!(entry.key[k / 64] >> (k % 64) & 1)) continue;
            const float* w = head.w2t + static_cast<std::size_t>(k) * units;
            for (int d = 0; d < rows; ++d) {
                const float s = coefficient(head, k, d);
                float* a = entry.affine + static_cast<std::size_t>(d) * units;
                for (int j = begin; j < end; ++j) a[j] += s * w[j];
            }
        }
        float* c = entry.affine + static_cast<std::size_t>(head.latent) * units;
        for (int j = begin; j < end; ++j) c[j] += head.b2[j];
    });
}

int AffinePieces::distance(const std::vector<std::uint64_t>& a,
                           const std::vector<std::uint64_t>& b) {
    int bits = 0;
    for (std::size_t w = 0; w < a.size(); ++w) bits += std::popcount(a[w] ^ b[w]);
    return bits;
}

// out = parent ± the rank-1 term of each hidden unit whose state differs, block by block of
// outputs (each w2t row is read once per flip). requires: &out != &parent.
void AffinePieces::derive(const AffineHead& head, Entry& out, const Entry& parent) {
    const int rows = head.latent + 1, units = head.units;
    std::vector<int> flips;
    std::vector<float> sign;
    for (int k = 0; k < head.hidden; ++k) {
        const bool now = out.key[k / 64] >> (k % 64) & 1,
                   before = parent.key[k / 64] >> (k % 64) & 1;
        if (now == before) continue;
        flips.push_back(k);
        sign.push_back(now ? 1.f : -1.f);
    }
    for_output_blocks(units, 1024, [&](int begin, int end) {
        for (int d = 0; d < rows; ++d) {
            const std::size_t offset = static_cast<std::size_t>(d) * units;
            std::copy(parent.affine + offset + begin, parent.affine + offset + end,
                      out.affine + offset + begin);
        }
        for (std::size_t f = 0; f < flips.size(); ++f) {
            const int k = flips[f];
            const float* w = head.w2t + static_cast<std::size_t>(k) * units;
            for (int d = 0; d < rows; ++d) {
                const float s = sign[f] * coefficient(head, k, d);
                float* a = out.affine + static_cast<std::size_t>(d) * units;
                for (int j = begin; j < end; ++j) a[j] += s * w[j];
            }
        }
    });
    out.flips = parent.flips + static_cast<int>(flips.size());
}

// A slot for a new pattern (a free one, else the least recently used entry not needed by this
// call), derived from the nearest entry when few units differ and its rounding has not drifted
// far, else summed from the weights.
int AffinePieces::add(const AffineHead& head, std::vector<std::uint64_t> key, std::uint64_t call) {
    int e = -1;
    if (static_cast<int>(entries_.size()) < capacity_) {
        if (!arena_) allocate(static_cast<std::size_t>(head.latent + 1) * head.units);
        e = static_cast<int>(entries_.size());
        entries_.push_back({});
        entries_[e].affine = arena_.get() + static_cast<std::size_t>(e) * entry_floats_;
    } else {
        for (std::size_t i = 0; i < entries_.size(); ++i)
            if (entries_[i].used < call && (e < 0 || entries_[i].used < entries_[e].used))
                e = int(i);
        LM_CHECK(e >= 0, "AffinePieces::forward: no entry to evict");
    }
    entries_[e].key = std::move(key);
    int parent = -1, best = k_max_flips + 1;
    for (std::size_t i = 0; i < entries_.size(); ++i) {
        if (int(i) == e) continue;
        const int bits = distance(entries_[i].key, entries_[e].key);
        if (bits < best && entries_[i].flips + bits <= k_max_drift) {
            best = bits;
            parent = int(i);
        }
    }
    if (parent >= 0)
        derive(head, entries_[e], entries_[parent]);
    else
        fill(head, entries_[e]);
    return e;
}

void AffinePieces::forward(const AffineHead& head, int n, const float* z,
                           const std::uint8_t* active, float* y, bool rectified) {
    LM_CHECK(n <= capacity_, "AffinePieces::forward: more rows than the table holds");
    const std::uint64_t call = ++calls_;
    std::vector<int> entry_of(n);
    for (int r = 0; r < n; ++r) {
        std::vector<std::uint64_t> key =
            key_of(head, active + static_cast<std::size_t>(r) * head.hidden);
        int e = find(key);
        if (e < 0) e = add(head, std::move(key), call);
        entries_[e].used = call;
        entry_of[r] = e;
    }
    const int units = head.units, latent = head.latent;
    // Blocks of outputs per thread, every row: a thread reads the same slice of each entry.
    for_output_blocks(units, 1024, [&](int begin, int end) {
        for (int r = 0; r < n; ++r) {
            const float* affine = entries_[entry_of[r]].affine;
            const float* zr = z + static_cast<std::size_t>(r) * latent;
            float* yr = y + static_cast<std::size_t>(r) * units;
            const float* c = affine + static_cast<std::size_t>(latent) * units;
            for (int j = begin; j < end; ++j) yr[j] = c[j];
            for (int d = 0; d < latent; ++d) {
                const float* a = affine + static_cast<std::size_t>(d) * units;
                const float s = zr[d];
                for (int j = begin; j < end; ++j) yr[j] += a[j] * s;
            }
            if (rectified)
                for (int j = begin; j < end; ++j) yr[j] = std::max(yr[j], 0.f);
        }
    });
}

bool AffinePieces::backward(const AffineHead& head, int n, const std::uint8_t* const* active_rows,
                            const float* dy, float* dz, const std::uint8_t* const* output_rows) {
    std::vector<int> entry_of(n);
    for (int r = 0; r < n; ++r) {
        entry_of[r] = find(key_of(head, active_rows[r]));
        if (entry_of[r] < 0) return false;
    }
    // A VJP's patterns count as used too: a point's entry then outlives the decodes that come
    // between its keep_decoded and its next VJP.
    for (const int e : entry_of) entries_[e].used = calls_;
    const int units = head.units, latent = head.latent;
#pragma omp parallel for collapse(2) schedule(static) if (n * latent >= 4)
    for (int r = 0; r < n; ++r)
        for (int d = 0; d < latent; ++d) {
            const float* a = entries_[entry_of[r]].affine + static_cast<std::size_t>(d) * units;
            const float* g = dy + static_cast<std::size_t>(r) * units;
            float sum = 0.f;
            if (output_rows) {
                const std::uint8_t* on = output_rows[r];
#pragma omp simd reduction(+ : sum)
                for (int j = 0; j < units; ++j) sum += on[j] ? a[j] * g[j] : 0.f;
            } else {
#pragma omp simd reduction(+ : sum)
                for (int j = 0; j < units; ++j) sum += a[j] * g[j];
            }
            dz[static_cast<std::size_t>(r) * latent + d] = sum;
        }
    return true;
}

}  // namespace lm
