// The tools' number reader (cli::parse_decimal) gives the correctly rounded double that
// glibc's strtod gives, bit for bit, on decimals of every shape its fast path takes and
// those it leaves to the full reading: up to 41 digits, leading zeros, signs, exponents;
// and refuses any other byte among the digits.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "cli/cli.hpp"
// Check's macros clash with the C++ headers above, so it comes last.
#include <check.h>

#include "otf_test.h"

namespace {

std::uint64_t bits(double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
}

// Reads `text` both ways; a message naming it when they differ, else empty.
std::string compare(const std::string& text) {
    double got = 0;
    std::string reason;
    if (!otf::cli::parse_decimal(text.data(), text.data() + text.size(), &got, &reason))
        return "'" + text + "' refused: " + reason;
    const double want = std::strtod(text.c_str(), nullptr);
    if (bits(got) == bits(want)) return {};
    char message[160];
    std::snprintf(message, sizeof message, "read as %.17g, strtod gives %.17g", got, want);
    return "'" + text + "' " + message;
}

}  // namespace

START_TEST(the_edges_of_the_fast_path_read_as_strtod_reads_them) {
    // 2^53 and one past it, 10^22 and 10^23, 19 and 20 digits, signed zeros.
    for (const char* text : {"9007199254740992", "9007199254740993", "1e22", "1e23", "1e-22", "1e-23",
                             "1234567890123456789", "12345678901234567890", "0.1", "-0", "+0.0", "-0e5",
                             "4.815034e-03", "-9.313505E+02", "5.", ".5", "0000000000000000000001.5e-3",
                             "1.7976931348623157e308", "4.9e-324", "2.2250738585072014e-308"})
        ck_assert_msg(compare(text).empty(), "%s", compare(text).c_str());
}
END_TEST

// Every byte but a digit, a point, an exponent's e and a sign, inside or after runs of
// digits that the reader takes eight at a time, makes the text not a number.
START_TEST(any_other_byte_among_digits_is_refused) {
    for (int c = 1; c < 256; ++c) {
        if (std::strchr("0123456789.eE+-", c) != nullptr) continue;
        for (const char* pattern : {"1234@5678", "12345678@9", "7@", "123456789012345@"}) {
            std::string text = pattern;
            text[text.find('@')] = static_cast<char>(c);
            double value = 0;
            std::string reason;
            ck_assert_msg(!otf::cli::parse_decimal(text.data(), text.data() + text.size(), &value, &reason),
                          "byte %d in '%s' read as %.17g", c, pattern, value);
        }
    }
}
END_TEST

START_TEST(random_decimals_read_as_strtod_reads_them) {
    std::mt19937_64 random(13);
    auto pick = [&](int n) { return static_cast<int>(random() % static_cast<std::uint64_t>(n)); };
    for (int i = 0; i < 200000; ++i) {
        std::string text = pick(3) == 0 ? "-" : pick(8) == 0 ? "+" : "";
        const int whole = pick(21), fraction = pick(3) == 0 ? -1 : pick(21);
        for (int d = 0; d < whole; ++d) text += static_cast<char>('0' + pick(10));
        if (fraction >= 0) text += '.';
        for (int d = 0; d < fraction; ++d) text += static_cast<char>('0' + pick(10));
        if (whole + std::max(fraction, 0) == 0) text += '7';
        if (pick(2) == 0) {
            text += pick(2) == 0 ? 'e' : 'E';
            text += pick(3) == 0 ? "-" : pick(3) == 0 ? "+" : "";
            const int digits = 1 + pick(2);  // within double range: 10^-140 to 10^119
            for (int d = 0; d < digits; ++d) text += static_cast<char>('0' + pick(10));
        }
        const std::string problem = compare(text);
        ck_assert_msg(problem.empty(), "%s", problem.c_str());
    }
}
END_TEST

int main() {
    Suite* suite = suite_create("parse_decimal");
    TCase* tc = tcase_create("strtod");
    tcase_add_test(tc, the_edges_of_the_fast_path_read_as_strtod_reads_them);
    tcase_add_test(tc, any_other_byte_among_digits_is_refused);
    tcase_add_test(tc, random_decimals_read_as_strtod_reads_them);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
