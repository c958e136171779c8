// A progress bar on stderr for long work, drawn only when stderr is a terminal, so logs
// and pipes stay clean.
#pragma once

#include <cstddef>
#include <string>

namespace otf::cli {

class Progress {
public:
    Progress(std::string label, std::size_t total);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    // Records that `done` of `total` steps are finished; redraws at most every percent.
    void update(std::size_t done);

private:
    void draw(std::size_t done);
    std::string label_;
    std::size_t total_;
    int last_percent_ = -1;
    bool enabled_;
};

}  // namespace otf::cli
