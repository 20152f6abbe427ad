#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/json.hpp"

using namespace bb;

TEST(Json, RoundTripKeepsValues) {
    json::Value v = json::parse(R"({"a": 1.5, "b": [true, null, "x\"y"], "c": {"d": -2e-3}})");
    EXPECT_DOUBLE_EQ(v.at("a").number(), 1.5);
    EXPECT_EQ(v.at("b").array().size(), 3u);
    EXPECT_EQ(v.at("b").array()[2].string(), "x\"y");
    json::Value back = json::parse(json::dump(v));
    EXPECT_DOUBLE_EQ(back.at("c").at("d").number(), -2e-3);
}

TEST(Json, ErrorsNameLineAndColumn) {
    try {
        json::parse("{\n  \"a\": ,\n}", "scene.json");
        FAIL() << "no exception";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find("scene.json:2:"), std::string::npos) << e.what();
    }
}

TEST(Json, NonFiniteIsWrittenAsNull) {
    json::Value v = json::Object{{"x", std::numeric_limits<double>::quiet_NaN()}};
    EXPECT_NE(json::dump(v, -1).find("null"), std::string::npos);
}

TEST(Csv, QuotedFieldsAndComments) {
    auto t = csv::parse("# comment\na,b\n1,\"x, y\"\n2,\"say \"\"hi\"\"\"\n", "t.csv");
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t.field(0, "b"), "x, y");
    EXPECT_EQ(t.field(1, "b"), "say \"hi\"");
    EXPECT_DOUBLE_EQ(t.number(1, "a"), 2.0);
}

TEST(Csv, BadNumberIsAClearError) {
    auto t = csv::parse("a\nabc\n", "t.csv");
    EXPECT_THROW(t.number(0, "a"), UserError);
    EXPECT_THROW(csv::parse("a,b\n1\n", "t.csv"), UserError);
}

TEST(Json, NumbersRoundTripExactly) {
    // Values the old %.10g writer rounded: a time step of a softened profile and a parameter hash
    // input must come back as the same double.
    for (const double d :
         {3.1622776601683795e-05, 0.1 + 0.2, 1.0 / 3.0, 5e7, -2.5e-300, 123456789.0}) {
        const json::Value back = json::parse(json::dump(json::Value(d), -1));
        EXPECT_EQ(back.number(), d) << json::dump(json::Value(d), -1);
    }
    EXPECT_EQ(json::dump(json::Value(3.0), -1), "3");  // integral values are written as integers
}

TEST(Json, CommentsAreAllowedInFiles) {
    const json::Value v = json::parse("// a scene\n{\"a\": 1 /* one */}\n", "scene.json");
    EXPECT_EQ(v.at("a").number(), 1.0);
}

TEST(Json, CheckKeysNamesTheNearestValidKey) {
    const json::Value v = json::parse(R"({"vel": [1, 0, 0], "radus": 0.005, "_comment": "ok"})");
    try {
        json::check_keys(v, {"pos", "vel", "radius"}, "particles[0]");
        FAIL() << "a misspelt key was accepted";
    } catch (const UserError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("particles[0]: unknown key 'radus' (did you mean 'radius'?)"),
                  std::string::npos)
            << m;
    }
    EXPECT_NO_THROW(json::check_keys(v, {"vel", "radius", "radus"}, "x"));
}

// Issue 28, item 6: a 40 kB file nested 20,000 levels deep crashed `scene` (rc 139, the stack).
// It is refused with the line and column of the first level too many; brackets inside strings and
// comments are not levels, and an ordinary depth still parses. Parsed in a child process, so that
// a crash fails this test instead of the whole program.
TEST(Json, NestingDeeperThanTheCapIsAClearError) {
    const auto outcome = [](const std::string& text) {
        int fds[2];
        if (pipe(fds) != 0) return std::string("pipe failed");
        const pid_t pid = fork();
        if (pid == 0) {
            close(fds[0]);
            std::string m = "parsed";
            try {
                json::parse(text, "deep.json");
            } catch (const UserError& e) {
                m = e.what();
            }
            if (write(fds[1], m.data(), m.size()) < 0) _exit(1);
            _exit(0);
        }
        close(fds[1]);
        std::string m;
        char buf[256];
        for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) m.append(buf, n);
        close(fds[0]);
        int st = 0;
        waitpid(pid, &st, 0);
        if (!WIFEXITED(st)) return "died of signal " + std::to_string(WTERMSIG(st));
        return m;
    };
    const std::string deep = "{\"a\":\n" + std::string(20000, '[') + std::string(20000, ']') + "}";
    const std::string m = outcome(deep);
    EXPECT_NE(m.find("deep.json:2:256: arrays and objects nested deeper than 256 levels"),
              std::string::npos)
        << m;
    EXPECT_EQ(outcome(std::string(256, '[') + std::string(256, ']')), "parsed");
    EXPECT_EQ(
        outcome("{\"s\": \"" + std::string(300, '[') + "\" /* " + std::string(300, '{') + " */}"),
        "parsed");
}
