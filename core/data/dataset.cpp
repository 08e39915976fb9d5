// Data set folders: frames in natural order, area-resized to the model's size, plus the
// optional poses and floor plan (read by core/data/poses.cpp and floorplan.cpp).
#include "core/data/dataset.h"

#include <algorithm>
#include <cctype>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/common/silenced_stderr.h"

namespace lm {

namespace fs = std::filesystem;

namespace {

bool is_image_name(const fs::path& p) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

// Decodes bytes into an 8-bit BGR image; InputError naming the file when not an image.
cv::Mat decode_image(const std::string& bytes, const fs::path& file) {
    check_jpeg_complete(bytes, file);
    cv::Mat image;
    try {
        const cv::Mat raw(1, int(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
        SilencedStderr quiet;  // libpng's own complaint about a damaged file
        image = cv::imdecode(raw, cv::IMREAD_COLOR);
    } catch (const cv::Exception&) {
        image.release();
    }
    if (image.empty()) throw_input_error(file.string(), "not a readable PNG or JPEG image");
    return image;
}

Image to_image(const cv::Mat& bgr, int width, int height) {
    cv::Mat sized = bgr;
    if (width > 0 && height > 0 && (bgr.cols != width || bgr.rows != height))
        cv::resize(bgr, sized, cv::Size(width, height), 0, 0, cv::INTER_AREA);
    Image out(sized.cols, sized.rows, 3);
    for (int y = 0; y < sized.rows; ++y)
        for (int x = 0; x < sized.cols; ++x) {
            const cv::Vec3b p = sized.at<cv::Vec3b>(y, x);
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = float(p[2 - c]) / 255.f;  // BGR → RGB
        }
    return out;
}

}  // namespace

void check_jpeg_complete(std::string_view bytes, const fs::path& file) {
    if (bytes.size() < 2 || std::uint8_t(bytes[0]) != 0xFF || std::uint8_t(bytes[1]) != 0xD8)
        return;
    std::size_t end = bytes.size();
    while (end > 2 && (bytes[end - 1] == '\0' || bytes[end - 1] == '\n'))
        --end;  // padding some writers add
    if (end < 4 || std::uint8_t(bytes[end - 2]) != 0xFF || std::uint8_t(bytes[end - 1]) != 0xD9)
        throw_input_error(file.string(), "truncated or damaged JPEG (no end-of-image marker)");
}

std::vector<fs::path> list_image_files(const fs::path& folder) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) throw_input_error(folder.string(), "no such folder");
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(folder, ec))
        if (entry.is_regular_file() && is_image_name(entry.path())) files.push_back(entry.path());
    if (ec) throw_input_error(folder.string(), "cannot list the folder: " + ec.message());
    if (files.empty()) throw_input_error(folder.string(), "no PNG or JPEG images in the folder");
    std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
        return natural_less(a.filename().string(), b.filename().string());
    });
    return files;
}

Image load_image(const fs::path& file, int width, int height) {
    return to_image(decode_image(read_file(file), file), width, height);
}

Dataset load_dataset(const fs::path& folder, int size) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        throw_input_error(folder.string(), "no such data set folder");
    if (size < 2) throw_input_error(folder.string(), "frame size must be at least 2");
    const fs::path frames_folder = folder / "frames";
    if (!fs::is_directory(frames_folder, ec))
        throw_input_error(frames_folder.string(),
                          "no frames folder (expected DATA/frames/000001.png …)");
    const auto files = list_image_files(frames_folder);
    const double bytes = double(files.size()) * 3 * size * size * sizeof(float);
    if (bytes > k_max_dataset_bytes)
        throw_input_error(folder.string(),
                          std::to_string(files.size()) + " frames at " + std::to_string(size) +
                              "x" + std::to_string(size) + " need " +
                              std::to_string(int(std::ceil(bytes / (1 << 30)))) +
                              " GiB in memory, more than the 8 GiB bound (use a smaller --size)");

    Dataset data;
    data.folder = fs::absolute(folder);
    data.width = data.height = size;
    data.channels = 3;
    data.frames.resize(Eigen::Index(files.size()), 3 * size * size);
    Sha256 digest;
    int first_w = 0, first_h = 0;
    for (std::size_t i = 0; i < files.size(); ++i) {
        const std::string bytes = read_file(files[i]);
        digest.update(bytes);
        const cv::Mat bgr = decode_image(bytes, files[i]);
        if (i == 0) {
            first_w = bgr.cols;
            first_h = bgr.rows;
        } else if (bgr.cols != first_w || bgr.rows != first_h) {
            throw_input_error(
                files[i].string(),
                "frame is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " but " +
                    files[0].filename().string() + " is " + std::to_string(first_w) + "x" +
                    std::to_string(first_h) + " (all frames must have one size)");
        }
        const std::vector<float> chw = to_chw(to_image(bgr, size, size));
        std::copy(chw.begin(), chw.end(), data.frames.row(Eigen::Index(i)).data());
        data.frame_files.push_back(files[i].filename().string());
    }
    const fs::path poses = folder / "poses.csv";
    if (fs::exists(poses)) {
        const std::string bytes = read_file(poses);
        digest.update(bytes);
        data.poses = read_poses_csv(poses);
        if (data.poses.size() != files.size())
            throw_input_error(poses.string(), std::to_string(data.poses.size()) + " poses for " +
                                                  std::to_string(files.size()) +
                                                  " frames (expected one per frame)");
    }
    const fs::path plan = folder / "floorplan.json";
    if (fs::exists(plan)) data.floorplan = read_floorplan(plan);
    const fs::path provenance = folder / "dataset.json";
    data.provenance = fs::exists(provenance) ? read_json(provenance) : nlohmann::json::object();
    data.hash = digest.hex();
    return data;
}

}  // namespace lm
