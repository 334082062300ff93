// Every file in tests/io/malformed/ is a broken case file that must be refused with one
// InputError. The expectations are in the file itself, as comment lines at the top:
//
//   # expect-key: catenary.contact_wire.tension     (dotted key path; empty for file-level errors)
//   # expect-line: 14                               (1-based line, or "none")
//   # expect-message: must be greater than 0        (a substring of the message; optional)
//
// A file without these lines (the empty file) expects a file-level error: no key, no line.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/case_loader.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kCorpus = fs::path(RAILCOSIM_SOURCE_DIR) / "tests" / "io" / "malformed";

std::vector<std::string> corpus_files() {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(kCorpus, ec))
        if (entry.is_regular_file() && entry.path().extension() == ".yaml") names.push_back(entry.path().filename());
    std::sort(names.begin(), names.end());
    return names;
}

struct Expectation {
    bool has_header = false;
    std::string key;
    int line = 0;  // 0: no line expected
    std::string message;
};

Expectation read_expectation(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    Expectation x;
    std::string l;
    auto value = [&](const std::string& tag, std::string& out) {
        if (l.rfind(tag, 0) != 0) return false;
        out = l.substr(tag.size());
        while (!out.empty() && (out.back() == '\r' || out.back() == ' ')) out.pop_back();
        x.has_header = true;
        return true;
    };
    while (std::getline(in, l) && l.rfind("#", 0) == 0) {
        std::string v;
        if (value("# expect-key:", v)) x.key = v.empty() ? v : v.substr(v.find_first_not_of(' '));
        if (value("# expect-line:", v)) x.line = v.find("none") != std::string::npos ? 0 : std::stoi(v);
        if (value("# expect-message:", v)) x.message = v.empty() ? v : v.substr(v.find_first_not_of(' '));
    }
    return x;
}

std::string test_name(const testing::TestParamInfo<std::string>& info) {
    std::string n = info.param.substr(0, info.param.size() - 5);  // drop ".yaml"
    for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return n;
}

class MalformedCase : public testing::TestWithParam<std::string> {};

}  // namespace

TEST(MalformedCorpus, HasAtLeastThirtyFiles) { EXPECT_GE(corpus_files().size(), 30u) << kCorpus; }

TEST_P(MalformedCase, IsRefusedWithOneLineInputError) {
    const fs::path path = kCorpus / GetParam();
    const Expectation x = read_expectation(path);
    if (!x.has_header) {
        ASSERT_EQ(fs::file_size(path), 0u) << "only the empty file may go without # expect- lines";
    }
    try {
        const railcosim::Case c = railcosim::io::load_case(path.string());
        FAIL() << "accepted: " << path << " (case " << c.name << ")";
    } catch (const railcosim::InputError& e) {
        const std::string msg = e.what();
        SCOPED_TRACE(msg);
        EXPECT_EQ(msg.find('\n'), std::string::npos) << "message is not one line";
        EXPECT_EQ(msg.find('\r'), std::string::npos) << "message is not one line";
        EXPECT_EQ(e.file(), path.string());
        EXPECT_EQ(msg.rfind(path.string(), 0), 0u) << "message does not start with the file name";
        EXPECT_EQ(e.key(), x.key);
        if (!x.key.empty()) {
            EXPECT_NE(msg.find(": " + x.key + ": "), std::string::npos) << "key not in the message";
        }
        EXPECT_EQ(e.line(), x.line);
        if (x.line > 0) {
            EXPECT_NE(msg.find(path.string() + ":" + std::to_string(x.line) + ":"), std::string::npos);
        }
        if (!x.message.empty()) {
            EXPECT_NE(msg.find(x.message), std::string::npos) << "expected: " << x.message;
        }
        if (!x.has_header) {
            EXPECT_NE(msg.find("empty case file"), std::string::npos);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Corpus, MalformedCase, testing::ValuesIn(corpus_files()), test_name);
