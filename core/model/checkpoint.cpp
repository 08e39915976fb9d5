#include "core/model/checkpoint.h"

#include <cstring>
#include <functional>
#include <map>

#include "core/common/error.h"
#include "core/common/files.h"

namespace lm {

namespace {

constexpr char k_magic[8] = {'L', 'M', 'V', 'A', 'E', '\r', '\n', '\x1a'};

template <class T>
void put(std::string& out, T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out.append(bytes, sizeof(T));
}

void put_tensor(std::string& out, const std::string& name, const std::vector<int>& dims,
                const float* values, std::size_t count) {
    put<std::uint32_t>(out, std::uint32_t(name.size()));
    out += name;
    put<std::uint32_t>(out, std::uint32_t(dims.size()));
    for (int d : dims) put<std::int64_t>(out, d);
    out.append(reinterpret_cast<const char*>(values), count * sizeof(float));
}

// Bounds-checked reader: running past the end means the file is truncated.
struct Reader {
    const std::string& bytes;
    std::size_t pos = 0;
    std::string file;
    template <class T>
    T get() {
        need(sizeof(T));
        T value;
        std::memcpy(&value, bytes.data() + pos, sizeof(T));
        pos += sizeof(T);
        return value;
    }
    std::string get_bytes(std::size_t n) {
        need(n);
        std::string out = bytes.substr(pos, n);
        pos += n;
        return out;
    }
    void need(std::size_t n) const {
        if (n > bytes.size() || pos > bytes.size() - n)
            throw_input_error(file,
                              "truncated checkpoint (" + std::to_string(bytes.size()) + " bytes)");
    }
};

struct StoredTensor {
    std::vector<std::int64_t> dims;
    std::size_t offset = 0, size = 0;  // its floats, in the file's bytes (copied out once, by take)
};

}  // namespace

namespace {

nlohmann::json optimizer_json(const nn::Optimizer* optimizer) {
    if (!optimizer) return nullptr;
    nlohmann::json o{{"name", optimizer->name()},
                     {"learning_rate", optimizer->learning_rate},
                     {"decay", optimizer->decay},
                     {"iterations", optimizer->iterations},
                     {"slots", optimizer->slot_names}};
    if (auto* r = dynamic_cast<const nn::RmsProp*>(optimizer)) {
        o["rho"] = r->rho;
        o["epsilon"] = r->epsilon;
    } else if (auto* a = dynamic_cast<const nn::Adam*>(optimizer)) {
        o["beta1"] = a->beta1;
        o["beta2"] = a->beta2;
        o["epsilon"] = a->epsilon;
    }
    return o;
}

// The parameters under `prefix`, then (when the optimiser holds a slot per parameter) its
// slots under "<optimizer_prefix><slot>/<parameter>"; returns how many tensors it wrote.
std::uint32_t put_network(std::string& body, const NamedParams& named, const std::string& prefix,
                          const nn::Optimizer* optimizer, const std::string& optimizer_prefix) {
    std::uint32_t count = 0;
    for (auto& [name, p] : named) {
        put_tensor(body, prefix + name, p->dims, p->value.ptr(), p->value.size());
        ++count;
    }
    const bool has_slots =
        optimizer && !optimizer->slots.empty() && optimizer->slots[0].size() == named.size();
    if (has_slots)
        for (std::size_t s = 0; s < optimizer->slots.size(); ++s)
            for (std::size_t i = 0; i < named.size(); ++i) {
                put_tensor(body, optimizer_prefix + optimizer->slot_names[s] + "/" + named[i].first,
                           named[i].second->dims, optimizer->slots[s][i].data(),
                           optimizer->slots[s][i].size());
                ++count;
            }
    return count;
}

}  // namespace

void save_checkpoint(const std::filesystem::path& file, Vae& vae, const nn::Optimizer* optimizer,
                     const nlohmann::json& training, Discriminator* discriminator,
                     const nn::Optimizer* discriminator_optimizer) {
    auto named = vae.named_parameters();
    nlohmann::json header;
    header["architecture"] = to_json(vae.config());
    header["parameters"] = vae.parameter_count();
    header["optimizer"] = optimizer_json(optimizer);
    header["training"] = training;
    if (discriminator)
        header["discriminator"] = {{"architecture", to_json(discriminator->config())},
                                   {"parameters", discriminator->parameter_count()},
                                   {"optimizer", optimizer_json(discriminator_optimizer)}};
    const std::string header_text = header.dump();

    std::string tensors;
    std::uint32_t count = put_network(tensors, named, "", optimizer, "optimizer/");
    if (discriminator)
        count += put_network(tensors, discriminator->named_parameters(), "discriminator/",
                             discriminator_optimizer, "discriminator/optimizer/");
    std::string body;
    put<std::uint32_t>(body, count);
    body += tensors;

    std::string out(k_magic, sizeof(k_magic));
    put<std::uint32_t>(out, k_checkpoint_version);
    const std::uint64_t total = sizeof(k_magic) + 4 + 8 + 8 + header_text.size() + body.size() + 4;
    put<std::uint64_t>(out, total);
    put<std::uint64_t>(out, header_text.size());
    out += header_text;
    out += body;
    put<std::uint32_t>(out, std::uint32_t(crc32_of(out)));
    LM_CHECK(out.size() == total, "checkpoint length");
    write_file_atomic(file, out);
}

namespace {

using Take = std::function<bool(const std::string&, const std::vector<int>&, float*, std::size_t)>;

// The optimiser a header describes (null when it holds none) with its slots when `slots` and
// the file holds them; throws InputError naming `where`.
std::unique_ptr<nn::Optimizer> read_optimizer(const nlohmann::json& o, const std::string& where,
                                              bool slots, const NamedParams& named,
                                              const std::string& prefix, const Take& take) {
    if (!o.is_object()) return nullptr;
    std::unique_ptr<nn::Optimizer> out;
    try {
        out =
            nn::make_optimizer(o.at("name").get<std::string>(), o.at("learning_rate").get<float>(),
                               o.at("decay").get<float>(), where + ": optimizer");
        out->iterations = o.at("iterations").get<std::int64_t>();
        if (auto* rms = dynamic_cast<nn::RmsProp*>(out.get())) {
            rms->rho = o.at("rho").get<float>();
            rms->epsilon = o.at("epsilon").get<float>();
        } else if (auto* adam = dynamic_cast<nn::Adam*>(out.get())) {
            adam->beta1 = o.at("beta1").get<float>();
            adam->beta2 = o.at("beta2").get<float>();
            adam->epsilon = o.at("epsilon").get<float>();
        }
    } catch (const nlohmann::json::exception& e) {
        throw_input_error(where, std::string("bad optimizer state: ") + e.what());
    }
    if (!slots || named.empty()) return out;
    const std::string first_slot = prefix + out->slot_names[0] + "/" + named[0].first;
    if (!take(first_slot, {}, nullptr, 0)) return out;
    out->slots.assign(out->slot_names.size(), {});
    for (std::size_t s = 0; s < out->slot_names.size(); ++s) {
        out->slots[s].resize(named.size());
        for (std::size_t i = 0; i < named.size(); ++i) {
            auto& dest = out->slots[s][i];
            dest.resize(named[i].second->value.size());
            take(prefix + out->slot_names[s] + "/" + named[i].first, named[i].second->dims,
                 dest.data(), dest.size());
        }
    }
    return out;
}

}  // namespace

namespace {

// The envelope around header and tensors: magic, format version, total length and CRC-32.
// Leaves r just past the total length. Returns the version. throws InputError naming the file
// and the problem.
std::uint32_t read_envelope(Reader& r) {
    const std::string& bytes = r.bytes;
    const std::string& where = r.file;
    if (bytes.size() < sizeof(k_magic) ||
        std::memcmp(bytes.data(), k_magic, sizeof(k_magic)) != 0) {
        if (bytes.size() < sizeof(k_magic) && std::memcmp(bytes.data(), k_magic, bytes.size()) == 0)
            throw_input_error(where,
                              "truncated checkpoint (" + std::to_string(bytes.size()) + " bytes)");
        throw_input_error(where, "not a latentmap model checkpoint (bad magic)");
    }
    r.pos = sizeof(k_magic);
    const auto version = r.get<std::uint32_t>();
    if (version > k_checkpoint_version)
        throw_input_error(where, "checkpoint format version " + std::to_string(version) +
                                     " is newer than this program reads (" +
                                     std::to_string(k_checkpoint_version) + "); update latentmap");
    if (version == 0) throw_input_error(where, "corrupted checkpoint (format version 0)");
    const auto total = r.get<std::uint64_t>();
    if (bytes.size() < total)
        throw_input_error(where, "truncated checkpoint (" + std::to_string(bytes.size()) + " of " +
                                     std::to_string(total) + " bytes)");
    if (bytes.size() > total)
        throw_input_error(where, "corrupted checkpoint (trailing bytes after the checksum)");
    std::uint32_t stored_crc;
    std::memcpy(&stored_crc, bytes.data() + bytes.size() - 4, 4);
    if (std::uint32_t(crc32_of(std::string_view(bytes.data(), bytes.size() - 4))) != stored_crc)
        throw_input_error(where, "corrupted checkpoint (CRC-32 mismatch)");
    return version;
}

// The JSON header (an object with "architecture"), read at r.
nlohmann::json read_header(Reader& r) {
    const auto header_size = r.get<std::uint64_t>();
    nlohmann::json header;
    try {
        header = nlohmann::json::parse(r.get_bytes(header_size));
    } catch (const nlohmann::json::exception& e) {
        throw_input_error(r.file, std::string("corrupted checkpoint header: ") + e.what());
    }
    if (!header.is_object() || !header.contains("architecture"))
        throw_input_error(r.file, "checkpoint header has no \"architecture\"");
    return header;
}

// Where each stored tensor's floats are, by name, read at r (the floats are skipped).
std::map<std::string, StoredTensor> read_tensor_index(Reader& r) {
    const std::string& where = r.file;
    std::map<std::string, StoredTensor> tensors;
    const auto count = r.get<std::uint32_t>();
    for (std::uint32_t t = 0; t < count; ++t) {
        const auto name_size = r.get<std::uint32_t>();
        std::string name = r.get_bytes(name_size);
        StoredTensor st;
        const auto rank = r.get<std::uint32_t>();
        if (rank > 8)
            throw_input_error(where, "tensor \"" + name + "\" has rank " + std::to_string(rank));
        std::uint64_t size = 1;
        for (std::uint32_t d = 0; d < rank; ++d) {
            st.dims.push_back(r.get<std::int64_t>());
            if (st.dims.back() < 0 || st.dims.back() > (1 << 30))
                throw_input_error(where, "tensor \"" + name + "\" has a bad dimension");
            size *= std::uint64_t(st.dims.back());
        }
        r.need(size * sizeof(float));
        st.offset = r.pos;
        st.size = size;
        r.pos += size * sizeof(float);
        tensors[name] = std::move(st);
    }
    return tensors;
}

// The discriminator and its optimiser from the header's "discriminator" record, when it has
// one, into out.
void read_discriminator(const nlohmann::json& header, std::uint32_t version, bool optimizer_slots,
                        const std::string& where, const Take& take, Checkpoint& out) {
    if (!header.contains("discriminator") || header["discriminator"].is_null()) return;
    const auto& dj = header["discriminator"];
    if (version < 2 || !dj.is_object())
        throw_input_error(where, "bad \"discriminator\" in the checkpoint header");
    const DiscriminatorConfig dc = discriminator_config_from_json(
        dj.value("architecture", nlohmann::json()), where + ": discriminator architecture");
    out.discriminator.emplace(Discriminator::with_zero_weights(dc));
    auto dnamed = out.discriminator->named_parameters();
    for (auto& [name, p] : dnamed)
        take("discriminator/" + name, p->dims, p->value.ptr(), p->value.size());
    out.discriminator_optimizer =
        read_optimizer(dj.value("optimizer", nlohmann::json()), where + ": discriminator",
                       optimizer_slots, dnamed, "discriminator/optimizer/", take);
}

}  // namespace

Checkpoint read_checkpoint(const std::filesystem::path& file, bool optimizer_slots) {
    const std::string where = file.string();
    if (!std::filesystem::exists(file)) throw_input_error(where, "no such checkpoint file");
    const std::string bytes = read_file(file);
    Reader r{bytes, 0, where};
    const std::uint32_t version = read_envelope(r);
    const nlohmann::json header = read_header(r);
    const VaeConfig config = vae_config_from_json(header["architecture"], where + ": architecture");
    const std::map<std::string, StoredTensor> tensors = read_tensor_index(r);

    Checkpoint out{Vae::with_zero_weights(config), nullptr,
                   header.value("training", nlohmann::json()), std::nullopt, nullptr};
    auto named = out.vae.named_parameters();
    // dest null: only whether the file holds `name`.
    const Take take = [&](const std::string& name, const std::vector<int>& dims, float* dest,
                          std::size_t size) {
        if (!dest) return tensors.count(name) > 0;
        auto it = tensors.find(name);
        if (it == tensors.end())
            throw_input_error(where, "checkpoint has no tensor \"" + name + "\"");
        const std::vector<std::int64_t> want(dims.begin(), dims.end());
        if (it->second.dims != want || it->second.size != size)
            throw_input_error(where,
                              "tensor \"" + name + "\" has the wrong shape for this architecture");
        std::memcpy(dest, bytes.data() + it->second.offset, size * sizeof(float));
        return true;
    };
    for (auto& [name, p] : named) take(name, p->dims, p->value.ptr(), p->value.size());

    out.optimizer = read_optimizer(header.value("optimizer", nlohmann::json()), where,
                                   optimizer_slots, named, "optimizer/", take);
    read_discriminator(header, version, optimizer_slots, where, take, out);
    return out;
}

Vae load_vae(const std::filesystem::path& checkpoint) {
    return std::move(read_checkpoint(checkpoint, false).vae);
}

}  // namespace lm
