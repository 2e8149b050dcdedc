#include <gtest/gtest.h>

#include "shader_library.h"

using namespace vct;

TEST(ShaderLibrary, IncludesExpandOnceWithLineDirectives) {
  ShaderLibrary lib({{"main.frag", "#version 450 core\n#include \"a.h\"\n#include \"a.h\"\nvoid main() {}\n"},
                     {"a.h", "float a() { return 1.0; }\n"}});
  ExpandedSource e = lib.expand("main.frag");
  ASSERT_EQ(e.files.size(), 2u);
  EXPECT_EQ(e.files[1], "a.h");
  EXPECT_EQ(e.text.find("#version 450 core\n"), 0u);
  EXPECT_EQ(e.text.find("float a()"), e.text.rfind("float a()"));  // once
  EXPECT_NE(e.text.find("#line 1 1\n"), std::string::npos);
  EXPECT_NE(e.text.find("#line 4 0\n"), std::string::npos);  // back in main.frag after includes
}

TEST(ShaderLibrary, MissingIncludeAndCyclesAreReported) {
  ShaderLibrary missing(std::map<std::string, std::string>{{"m.frag", "#version 450 core\n#include \"nope.h\"\n"}});
  EXPECT_THROW(missing.expand("m.frag"), ShaderError);
  ShaderLibrary cyc(std::map<std::string, std::string>{{"a.h", "#include \"b.h\"\n"}, {"b.h", "#include \"a.h\"\n"}});
  EXPECT_THROW(cyc.expand("a.h"), ShaderError);
}

TEST(ShaderLibrary, DriverLogsMapToFileAndLine) {
  std::vector<std::string> files = {"deferred.frag", "interop.h"};
  EXPECT_EQ(ShaderLibrary::map_log("1:12(3): error: syntax error", files),
            "interop.h:12:3:: error: syntax error\n");
  EXPECT_EQ(ShaderLibrary::map_log("0(7) : error C0000: bad", files),
            "deferred.frag:7: error C0000: bad\n");
}

TEST(ShaderLibrary, EmbeddedShadersArePresent) {
  ShaderLibrary lib;
  for (const char* f : {"deferred.comp", "gbuffer.frag", "shadow.vert", "interop.h"})
    EXPECT_NO_THROW(lib.expand(f)) << f;
}
