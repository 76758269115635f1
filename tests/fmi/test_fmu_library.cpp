// The binary: found for this platform, every function there, an instance the FMU accepts.
#include <doctest/doctest.h>

#include "cicada/fmi/fmu_error.hpp"
#include "cicada/fmi/instance.hpp"
#include "fmu_fixtures.hpp"

using namespace fmi_test;

namespace {

template <typename F>
std::string refusal(F&& f) {
  try {
    f();
  } catch (const cf::FmuError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("an FMU without a binary for this platform names the platforms it has") {
  const std::vector<Entry> entries = entries_of(test_fmu("first_order"));
  std::vector<Entry> windows_only;
  for (const Entry& e : entries)
    if (e.name.find("binaries/") != 0) windows_only.push_back(e);
  windows_only.push_back({"binaries/win64/first_order.dll", "MZ"});
  windows_only.push_back({"binaries/darwin64/first_order.dylib", "x"});
  const cf::Fmu fmu = cf::Fmu::Open(make_zip("windows_only.fmu", windows_only), options());
  CHECK(fmu.description().model_name == "first_order");  // still describable
  const std::string e = refusal([&] { cf::CoSimulation cs(fmu, "a"); });
  CHECK(e.find("windows_only.fmu: no binary for this platform (binaries/linux64/first_order.so)") != std::string::npos);
  CHECK(e.find("the archive has binaries for: darwin64, win64") != std::string::npos);
}

TEST_CASE("a binary that lacks an FMI function names it") {
  const cf::Fmu fmu = cf::Fmu::Open(test_fmu("first_order_no_do_step"), options());
  const std::string e = refusal([&] { cf::CoSimulation cs(fmu, "a"); });
  CHECK(e.find("first_order_no_do_step.fmu: its binary first_order.so lacks the FMI function fmi2DoStep") != std::string::npos);
  cf::ModelExchange me(fmu, "b");  // model exchange needs no fmi2DoStep
  CHECK(me.number_of_states() == 1);
}

TEST_CASE("a GUID that does not match the binary's is refused with the FMU's own words") {
  const fs::path original = test_fmu("first_order");
  std::string md = read_text(fs::path(cf::Fmu::Open(original, options()).folder()) / "modelDescription.xml");
  const std::string guid = "{c1cada00-f1a5-4f0e-8d2b-000000000001}";
  md.replace(md.find(guid), guid.size(), "{00000000-0000-0000-0000-000000000000}");
  const cf::Fmu fmu = cf::Fmu::Open(make_zip("wrong_guid.fmu", entries_of(original, {{"modelDescription.xml", md}})), options());
  const std::string e = refusal([&] { cf::ModelExchange me(fmu, "a"); });
  CHECK(e.find("wrong_guid.fmu: fmi2Instantiate returned no instance") != std::string::npos);
  CHECK(e.find("wrong GUID {00000000-0000-0000-0000-000000000000}") != std::string::npos);
}

TEST_CASE("an instantiation token mismatch in an FMI 3 Reference FMU is refused") {
  const fs::path original = reference_fmu(3, "Dahlquist");
  if (original.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
  std::string md = read_text(cf::Fmu::Open(original, options()).folder() / "modelDescription.xml");
  const std::size_t at = md.find("instantiationToken=\"") + 20;
  md.replace(at, md.find('"', at) - at, "{bogus}");
  const cf::Fmu fmu = cf::Fmu::Open(make_zip("wrong_token.fmu", entries_of(original, {{"modelDescription.xml", md}})), options());
  const std::string e = refusal([&] { cf::CoSimulation cs(fmu, "a"); });
  CHECK(e.find("wrong_token.fmu: fmi3InstantiateCoSimulation returned no instance") != std::string::npos);
}

TEST_CASE("an interface the FMU does not declare is refused by name") {
  std::string md = read_text(cf::Fmu::Open(test_fmu("first_order"), options()).folder() / "modelDescription.xml");
  const std::string me = "<ModelExchange modelIdentifier=\"first_order\"/>";
  md.erase(md.find(me), me.size());
  const cf::Fmu fmu = cf::Fmu::Open(make_zip("cs_only.fmu", entries_of(test_fmu("first_order"), {{"modelDescription.xml", md}})), options());
  CHECK_FALSE(fmu.Has(cf::Interface::model_exchange));
  CHECK(refusal([&] { cf::ModelExchange m(fmu, "a"); }).find("cs_only.fmu: has no model exchange interface") != std::string::npos);
}
