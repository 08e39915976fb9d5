#include "core/common/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <openssl/evp.h>
#include <zlib.h>
#include <nlohmann/json.hpp>

#include "core/common/error.h"

namespace lm {

namespace {

// Owns a POSIX file descriptor.
class FileDescriptor {
  public:
    explicit FileDescriptor(int fd) : fd_(fd) {}
    ~FileDescriptor() {
        if (fd_ >= 0) ::close(fd_);
    }
    FileDescriptor(const FileDescriptor&) = delete;
    FileDescriptor& operator=(const FileDescriptor&) = delete;
    int get() const { return fd_; }
    int release() {
        int fd = fd_;
        fd_ = -1;
        return fd;
    }

  private:
    int fd_;
};

}  // namespace

void write_file_atomic(const fs::path& path, std::string_view bytes) {
    std::error_code ec;
    if (path.has_parent_path()) {
        fs::create_directories(path.parent_path(), ec);
        if (ec)
            throw_input_error(path.parent_path().string(), "cannot create folder: " + ec.message());
    }
    std::string name =
        ".";  // built by appends: GCC 12 flags the operator+ chain (-Wrestrict, a false positive)
    name += path.filename().string();
    name += ".tmp.";
    name += std::to_string(::getpid());
    const fs::path temporary = path.parent_path() / name;
    FileDescriptor fd(::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
    if (fd.get() < 0)
        throw_input_error(path.string(), std::string("cannot write: ") + std::strerror(errno));
    size_t written = 0;
    while (written < bytes.size()) {
        ssize_t n = ::write(fd.get(), bytes.data() + written, bytes.size() - written);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            int saved = errno;
            ::unlink(temporary.c_str());
            throw_input_error(path.string(), std::string("cannot write: ") + std::strerror(saved));
        }
        written += static_cast<size_t>(n);
    }
    if (::fsync(fd.get()) != 0 || ::close(fd.release()) != 0) {
        int saved = errno;
        ::unlink(temporary.c_str());
        throw_input_error(path.string(), std::string("cannot write: ") + std::strerror(saved));
    }
    if (::rename(temporary.c_str(), path.c_str()) != 0) {
        int saved = errno;
        ::unlink(temporary.c_str());
        throw_input_error(path.string(),
                          std::string("cannot rename into place: ") + std::strerror(saved));
    }
}

namespace {

// The file opened for binary reading; InputError naming it when missing, a folder, or unreadable.
std::ifstream open_for_reading(const fs::path& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw_input_error(path.string(), "no such file");
    if (fs::is_directory(path, ec))
        throw_input_error(path.string(), "expected a file, found a folder");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw_input_error(path.string(), "cannot read");
    return in;
}

}  // namespace

std::string read_file(const fs::path& path) {
    std::ifstream in = open_for_reading(path);
    // One read of the size on disk: streaming into an ostringstream regrew and copied its
    // buffer at every doubling up to the file's size, and then copied it once more.
    std::error_code ec;
    const auto expected = fs::file_size(path, ec);
    std::string bytes(ec ? 0 : static_cast<std::size_t>(expected), '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    bytes.resize(static_cast<std::size_t>(in.gcount()));
    if (in.good() && in.peek() != std::ifstream::traits_type::eof()) {  // it grew since file_size
        std::ostringstream rest;
        rest << in.rdbuf();
        bytes += rest.str();
    }
    if (in.bad()) throw_input_error(path.string(), "read failed");
    return bytes;
}

void write_json_atomic(const fs::path& path, const nlohmann::json& value) {
    write_file_atomic(path, value.dump(2) + "\n");
}

nlohmann::json read_json(const fs::path& path) {
    const std::string text = read_file(path);
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        // parse_error, and out_of_range for numbers beyond double (found by fuzz_floorplan).
        throw_input_error(path.string(), std::string("malformed JSON (") + e.what() + ")");
    }
}

void check_run_format(const nlohmann::json& config, const fs::path& file) {
    if (!config.is_object() || !config.contains("format")) return;
    const auto& f = config["format"];
    if (!f.is_number_integer() || f.get<long long>() < 1)
        throw_input_error(file.string(), "field \"format\": expected a positive integer");
    if (f.get<long long>() > k_run_format)
        throw_input_error(file.string(), "run folder format " + std::to_string(f.get<long long>()) +
                                             " is newer than this latentmap reads (" +
                                             std::to_string(k_run_format) +
                                             "); use a newer latentmap");
}

Sha256::Sha256() : context_(EVP_MD_CTX_new()) {
    LM_CHECK(context_ != nullptr &&
                 EVP_DigestInit_ex(static_cast<EVP_MD_CTX*>(context_), EVP_sha256(), nullptr) == 1,
             "SHA-256 init");
}

Sha256::~Sha256() {
    EVP_MD_CTX_free(static_cast<EVP_MD_CTX*>(context_));
}

void Sha256::update(std::string_view bytes) {
    LM_CHECK(EVP_DigestUpdate(static_cast<EVP_MD_CTX*>(context_), bytes.data(), bytes.size()) == 1,
             "SHA-256 update");
}

std::string Sha256::hex() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int length = 0;
    LM_CHECK(EVP_DigestFinal_ex(static_cast<EVP_MD_CTX*>(context_), digest, &length) == 1,
             "SHA-256 final");
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (unsigned int i = 0; i < length; ++i) {
        out.push_back(digits[digest[i] >> 4]);
        out.push_back(digits[digest[i] & 15]);
    }
    return out;
}

std::string sha256_hex(std::string_view bytes) {
    Sha256 digest;
    digest.update(bytes);
    return digest.hex();
}

// Streams the file in 1 MB pieces: reading a checkpoint whole to hash it costs more
// (allocation and page faults) than the hash.
std::string sha256_file(const fs::path& path) {
    std::ifstream in = open_for_reading(path);
    Sha256 digest;
    std::vector<char> buffer(1 << 20);
    while (in) {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        digest.update(std::string_view(buffer.data(), static_cast<std::size_t>(in.gcount())));
    }
    if (in.bad()) throw_input_error(path.string(), "read failed");
    return digest.hex();
}

unsigned long crc32_of(std::string_view bytes) {
    return ::crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()),
                   static_cast<uInt>(bytes.size()));
}

bool natural_less(const std::string& a, const std::string& b) {
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (std::isdigit(static_cast<unsigned char>(a[i])) &&
            std::isdigit(static_cast<unsigned char>(b[j]))) {
            size_t i_end = i, j_end = j;
            while (i_end < a.size() && std::isdigit(static_cast<unsigned char>(a[i_end]))) ++i_end;
            while (j_end < b.size() && std::isdigit(static_cast<unsigned char>(b[j_end]))) ++j_end;
            std::string_view da(a.data() + i, i_end - i), db(b.data() + j, j_end - j);
            while (da.size() > 1 && da.front() == '0') da.remove_prefix(1);
            while (db.size() > 1 && db.front() == '0') db.remove_prefix(1);
            if (da.size() != db.size()) return da.size() < db.size();
            if (da != db) return da < db;
            i = i_end;
            j = j_end;
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i;
            ++j;
        }
    }
    if ((a.size() - i) != (b.size() - j)) return (a.size() - i) < (b.size() - j);
    return a < b;
}

}  // namespace lm
