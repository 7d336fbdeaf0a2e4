#include <gtest/gtest.h>

#include "scenario/units.hpp"

using namespace tribo;

static Quantity q(const char *text) {
  std::string why;
  auto r = parse_quantity(text, &why);
  EXPECT_TRUE(r.has_value()) << text << ": " << why;
  return r.value_or(Quantity{});
}

TEST(Units, PrefixesAndCompounds) {
  EXPECT_DOUBLE_EQ(q("3 mm").value, 3e-3);
  EXPECT_EQ(q("3 mm").dim, dimension_named("length").dim);
  EXPECT_DOUBLE_EQ(q("2.4 GPa").value, 2.4e9);
  EXPECT_DOUBLE_EQ(q("1140 kg/m^3").value, 1140.0);
  EXPECT_EQ(q("1140 kg/m^3").dim, dimension_named("density").dim);
  EXPECT_DOUBLE_EQ(q("9.81 m/s^2").value, 9.81);
  EXPECT_EQ(q("9.81 m/s^2").dim, dimension_named("acceleration").dim);
  EXPECT_DOUBLE_EQ(q("1 us").value, 1e-6);
  EXPECT_DOUBLE_EQ(q("10 min").value, 600.0);
  EXPECT_DOUBLE_EQ(q("50 Hz").value, 50.0);
  EXPECT_DOUBLE_EQ(q("10 kV").value, 1e4);
  EXPECT_EQ(q("10 kV").dim, dimension_named("voltage").dim);
  EXPECT_NEAR(q("4.3 eV").value, 4.3 * 1.602176634e-19, 1e-30);
  EXPECT_NEAR(q("90 deg").value, 1.5707963267948966, 1e-15);
  EXPECT_DOUBLE_EQ(q("3 MV/m").value, 3e6);
  EXPECT_EQ(q("3 MV/m").dim, dimension_named("electric field").dim);
  EXPECT_DOUBLE_EQ(q("16 g").value, 0.016);
  EXPECT_DOUBLE_EQ(q("500 nm").value, 5e-7);
  EXPECT_DOUBLE_EQ(q("1000 N/m").value, 1000.0);
  EXPECT_EQ(q("1000 N/m").dim, dimension_named("stiffness").dim);
}

TEST(Units, Rejects) {
  std::string why;
  EXPECT_FALSE(parse_quantity("mm", &why));
  EXPECT_FALSE(parse_quantity("3 furlongs", &why));
  EXPECT_NE(why.find("furlongs"), std::string::npos);
  EXPECT_FALSE(parse_quantity("3 m/s/s", &why));
  EXPECT_FALSE(parse_quantity("3 m^x", &why));
  EXPECT_FALSE(parse_quantity("1e999 m", &why));
}

TEST(Units, Describes) {
  EXPECT_EQ(describe_dimension(q("50 mm").dim), "a length");
  EXPECT_EQ(describe_dimension(q("5 Hz").dim), "a frequency");
  EXPECT_EQ(describe_dimension(q("5").dim), "a plain number");
}
