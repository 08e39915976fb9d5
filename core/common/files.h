// File helpers shared by every layer. Every write is atomic: the bytes go to a temporary
// file in the same folder, are flushed to disk, and the file is renamed over the target, so
// a killed process never leaves a half-written file under its final name.
// Every read failure is an InputError naming the path.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace lm {

namespace fs = std::filesystem;

// ensures: `path` holds exactly `bytes`, or is unchanged and an InputError was thrown.
// Creates missing parent folders.
void write_file_atomic(const fs::path& path, std::string_view bytes);

// throws InputError("<path>: cannot read ...") when the file is missing or unreadable.
std::string read_file(const fs::path& path);

// JSON with 2-space indentation and a final newline.
void write_json_atomic(const fs::path& path, const nlohmann::json& value);

// throws InputError naming the path (and the parser's position) on malformed JSON.
nlohmann::json read_json(const fs::path& path);

// Run folders carry "format": k_run_format in config.json. A newer format is refused with an
// InputError naming the file; a missing field reads as format 1 (runs made before it existed).
constexpr int k_run_format = 1;
void check_run_format(const nlohmann::json& config, const fs::path& file);

// Incremental SHA-256 (OpenSSL's EVP behind a small type): update() any number of times,
// then hex() once.
class Sha256 {
  public:
    Sha256();
    ~Sha256();
    Sha256(const Sha256&) = delete;
    Sha256& operator=(const Sha256&) = delete;
    void update(std::string_view bytes);
    std::string hex();  // lower-case hex digest; ends the hash

  private:
    void* context_;  // EVP_MD_CTX
};

// Hex SHA-256 of bytes / of a file's contents (the file streamed, not read whole).
std::string sha256_hex(std::string_view bytes);
std::string sha256_file(const fs::path& path);

// zlib CRC-32.
unsigned long crc32_of(std::string_view bytes);

// Natural order for file names: "2.png" < "10.png"; ties broken lexicographically.
bool natural_less(const std::string& a, const std::string& b);

}  // namespace lm
