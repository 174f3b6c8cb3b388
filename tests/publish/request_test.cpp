#include "publish/request.hpp"

#include <gtest/gtest.h>

namespace probeless::publish {
namespace {

Request ok(const std::string& line) {
  auto r = parse_request(line);
  if (auto* e = std::get_if<std::string>(&r)) ADD_FAILURE() << line << ": " << *e;
  return std::holds_alternative<Request>(r) ? std::get<Request>(r) : Request{};
}

std::string error(const std::string& line) {
  auto r = parse_request(line);
  EXPECT_TRUE(std::holds_alternative<std::string>(r)) << line;
  return std::holds_alternative<std::string>(r) ? std::get<std::string>(r) : "";
}

TEST(ParseRequest, Commands) {
  EXPECT_EQ(ok(R"({"cmd":"poll"})").kind, Request::Kind::Poll);
  EXPECT_EQ(ok(R"({"cmd":"poll","frame":"yup"})").frame, VectorFrame::Yup);
  EXPECT_EQ(ok(R"({"cmd":"status"})").kind, Request::Kind::Status);
  EXPECT_EQ(ok(R"({"cmd":"version"})").kind, Request::Kind::Version);
  const Request w = ok(R"({"cmd":"watch","enable":false,"every":5,"frame":"camera"})");
  EXPECT_EQ(w.kind, Request::Kind::Watch);
  EXPECT_FALSE(w.enable);
  EXPECT_EQ(w.every, 5);
  EXPECT_EQ(w.frame, VectorFrame::Camera);
  const Request d = ok(R"({"cmd":"watch"})");
  EXPECT_TRUE(d.enable);
  EXPECT_EQ(d.every, 1);
  EXPECT_EQ(d.frame, VectorFrame::Enu);
  EXPECT_EQ(d.smooth_s, 0.0);
  EXPECT_DOUBLE_EQ(ok(R"({"cmd":"watch","smooth_s":2.5})").smooth_s, 2.5);
  EXPECT_DOUBLE_EQ(ok(R"({"cmd":"watch","smooth_s":3})").smooth_s, 3.0);
}

TEST(ParseRequest, ErrorsSayWhat) {
  EXPECT_NE(error("{nope").find("not valid JSON"), std::string::npos);
  EXPECT_NE(error("[1,2]").find("JSON object"), std::string::npos);
  EXPECT_NE(error(R"({"command":"poll"})").find("cmd"), std::string::npos);
  EXPECT_NE(error(R"({"cmd":7})").find("cmd"), std::string::npos);
  EXPECT_NE(error(R"({"cmd":"fly"})").find("unknown cmd \"fly\""), std::string::npos);
  EXPECT_NE(error(R"({"cmd":"poll","frmae":"yup"})").find("frmae"), std::string::npos);
  EXPECT_NE(error(R"({"cmd":"poll","frame":"ned"})").find("ned"), std::string::npos);
  EXPECT_NE(error(R"({"cmd":"watch","enable":"yes"})").find("enable"), std::string::npos);
  EXPECT_NE(error(R"({"cmd":"watch","every":0})").find("every"), std::string::npos);
  EXPECT_NE(error(R"({"cmd":"watch","every":1.5})").find("every"), std::string::npos);
  EXPECT_NE(error(R"({"cmd":"watch","smooth_s":-1})").find("smooth_s"), std::string::npos);
  EXPECT_NE(error(R"({"cmd":"watch","smooth_s":"2"})").find("smooth_s"), std::string::npos);
  EXPECT_NE(error(R"({"cmd":"watch","smooth_s":1e9})").find("smooth_s"), std::string::npos);
  EXPECT_NE(error(R"({"cmd":"poll","smooth_s":1})").find("smooth_s"), std::string::npos);
  EXPECT_NE(error(std::string("\x00\xff\xfe", 3)).find("JSON"), std::string::npos);
}

}  // namespace
}  // namespace probeless::publish
