#include "core/data/poses.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <regex>
#include <sstream>

#include "core/common/csv.h"
#include "core/common/error.h"
#include "core/common/files.h"

namespace lm {

namespace {

const char* const k_csv_header = "frame,x,y,z,yaw_deg,pitch_deg,room";

std::string where_line(const fs::path& file, int line) {
    return file.string() + ":" + std::to_string(line);
}

std::vector<std::string> split_lines(const std::string& text) {
    std::vector<std::string> lines;
    std::string line;
    std::istringstream in(text);
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        lines.push_back(line);
    }
    return lines;
}

std::string trim(const std::string& s) {
    size_t a = s.find_first_not_of(" \t");
    if (a == std::string::npos) return "";
    size_t b = s.find_last_not_of(" \t");
    return s.substr(a, b - a + 1);
}

bool parse_double(const std::string& text, double& value) {
    std::string s = trim(text);
    if (s.empty()) return false;
    char* end = nullptr;
    value = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && std::isfinite(value);
}

std::string format_double(double v) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.6f", v);
    std::string s = buffer;
    if (s == "-0.000000") s = "0.000000";
    return s;
}

}  // namespace

void yaw_pitch_from_view(double dx, double dy, double dz, double& yaw_deg, double& pitch_deg) {
    yaw_deg = std::atan2(dy, dx) * 180.0 / std::numbers::pi;
    pitch_deg = std::atan2(dz, std::hypot(dx, dy)) * 180.0 / std::numbers::pi;
}

std::vector<Pose> read_poses_csv(const fs::path& file) {
    const CsvTable table = read_csv(file);
    const std::vector<std::string> header = {"frame",   "x",         "y",   "z",
                                             "yaw_deg", "pitch_deg", "room"};
    if (table.header != header)
        throw_input_error(where_line(file, 1),
                          std::string("expected the header \"") + k_csv_header + "\"");
    std::vector<Pose> poses;
    for (const CsvRow& row : table.rows) {
        row.expect_fields(header.size(), k_csv_header);
        Pose p;
        p.frame = row.integer(0, "frame");
        if (p.frame < 1)
            throw_input_error(row.where(), "field 'frame': expected a positive integer, found '" +
                                               row.fields[0] + "'");
        double* values[] = {&p.x, &p.y, &p.z, &p.yaw_deg, &p.pitch_deg};
        for (std::size_t k = 0; k < 5; ++k) *values[k] = row.number(1 + k, header[1 + k]);
        p.room = trim(row.fields[6]);
        if (!poses.empty() && p.frame <= poses.back().frame)
            throw_input_error(row.where(), "field 'frame': expected frames in increasing order");
        poses.push_back(p);
    }
    return poses;
}

void write_poses_csv(const fs::path& file, const std::vector<Pose>& poses) {
    std::string out = std::string(k_csv_header) + "\n";
    for (const Pose& p : poses) {
        out += std::to_string(p.frame) + "," + format_double(p.x) + "," + format_double(p.y) + "," +
               format_double(p.z) + "," + format_double(p.yaw_deg) + "," +
               format_double(p.pitch_deg) + "," + csv_field(p.room) + "\n";
    }
    write_file_atomic(file, out);
}

std::vector<TimedPose> read_tum_poses(const fs::path& file) {
    const std::vector<std::string> lines = split_lines(read_file(file));
    std::vector<TimedPose> poses;
    for (size_t i = 0; i < lines.size(); ++i) {
        const int number = static_cast<int>(i) + 1;
        std::string line = trim(lines[i]);
        if (line.empty() || line[0] == '#') continue;
        std::istringstream in(line);
        std::vector<std::string> tokens;
        for (std::string t; in >> t;) tokens.push_back(t);
        if (tokens.size() != 8)
            throw_input_error(where_line(file, number),
                              "expected 8 numbers \"timestamp tx ty tz qx qy qz qw\", found " +
                                  std::to_string(tokens.size()) + " fields");
        double v[8];
        for (int k = 0; k < 8; ++k)
            if (!parse_double(tokens[k], v[k]))
                throw_input_error(where_line(file, number),
                                  "expected a number, found \"" + tokens[k] + "\"");
        const double qx = v[4], qy = v[5], qz = v[6], qw = v[7];
        const double norm = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
        if (norm < 1e-6)
            throw_input_error(where_line(file, number),
                              "expected a unit quaternion, found a zero one");
        const double x = qx / norm, y = qy / norm, z = qz / norm, w = qw / norm;
        // Third column of R(q): the camera's optical axis (+z) in world coordinates.
        const double dx = 2 * (x * z + w * y), dy = 2 * (y * z - w * x),
                     dz = 1 - 2 * (x * x + y * y);
        TimedPose tp;
        // Second column of R(q), negated: the camera's up.
        tp.camera_up = {-2 * (x * y - w * z), -(1 - 2 * (x * x + z * z)), -2 * (y * z + w * x)};
        tp.time = v[0];
        tp.pose.x = v[1];
        tp.pose.y = v[2];
        tp.pose.z = v[3];
        yaw_pitch_from_view(dx, dy, dz, tp.pose.yaw_deg, tp.pose.pitch_deg);
        poses.push_back(tp);
    }
    if (poses.empty())
        throw_input_error(file.string(),
                          "expected at least one pose line \"timestamp tx ty tz qx qy qz qw\"");
    return poses;
}

Vec3d from_7scenes_axes(const Vec3d& file) {
    return {file[0], file[2], -file[1]};
}
Vec3d to_7scenes_axes(const Vec3d& ours) {
    return {ours[0], -ours[2], ours[1]};
}

std::vector<Pose> read_7scenes_poses(const fs::path& folder, std::vector<Vec3d>* camera_up) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        throw_input_error(folder.string(), "expected a folder of frame-NNNNNN.pose.txt files");
    static const std::regex pattern(R"(frame-(\d+)\.pose\.txt)");
    std::map<long, fs::path> files;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
        std::smatch m;
        const std::string name = entry.path().filename().string();
        if (!std::regex_match(name, m, pattern)) continue;
        if (m[1].length() > 9)
            throw_input_error(entry.path().string(), "expected a frame number of at most 9 digits");
        files[std::stol(m[1].str())] = entry.path();
    }
    if (files.empty())
        throw_input_error(folder.string(), "expected frame-NNNNNN.pose.txt files, found none");
    std::vector<Pose> poses;
    for (const auto& [index, file] : files) {
        const std::vector<std::string> lines = split_lines(read_file(file));
        double m[4][4];
        int row = 0;
        for (size_t i = 0; i < lines.size(); ++i) {
            const int number = static_cast<int>(i) + 1;
            std::string line = trim(lines[i]);
            if (line.empty()) continue;
            if (row >= 4)
                throw_input_error(where_line(file, number),
                                  "expected exactly 4 rows of a 4x4 matrix");
            std::istringstream in(line);
            std::vector<std::string> tokens;
            for (std::string t; in >> t;) tokens.push_back(t);
            if (tokens.size() != 4)
                throw_input_error(
                    where_line(file, number),
                    "expected 4 numbers in a matrix row, found " + std::to_string(tokens.size()));
            for (int k = 0; k < 4; ++k)
                if (!parse_double(tokens[k], m[row][k]))
                    throw_input_error(where_line(file, number),
                                      "expected a number, found \"" + tokens[k] + "\"");
            ++row;
        }
        if (row != 4)
            throw_input_error(
                file.string(),
                "expected 4 rows of a 4x4 camera-to-world matrix, found " + std::to_string(row));
        // 7-Scenes world frame: y down, z forward (KinectFusion). Ours: z up, ground x-y.
        // (x, y, z)_ours = (x, z, -y)_7scenes, a proper rotation.
        Pose p;
        p.frame = static_cast<int>(index) + 1;
        p.x = m[0][3];
        p.y = m[2][3];
        p.z = -m[1][3];
        const double dx = m[0][2], dy = m[2][2], dz = -m[1][2];
        yaw_pitch_from_view(dx, dy, dz, p.yaw_deg, p.pitch_deg);
        poses.push_back(p);
        if (camera_up) camera_up->push_back(from_7scenes_axes({-m[0][1], -m[1][1], -m[2][1]}));
    }
    return poses;
}

double pose_distance_m(const Pose& a, const Pose& b) {
    return std::hypot(a.x - b.x, a.y - b.y);
}

double pose_heading_change_deg(const Pose& a, const Pose& b) {
    double d = std::fmod(std::fabs(a.yaw_deg - b.yaw_deg), 360.0);
    return d > 180.0 ? 360.0 - d : d;
}

}  // namespace lm
