// bus::validate / bus::security_files on an enclave directory: a complete one gives absolute
// paths of all six files (and crl.pem only when present); each missing file is named in the
// one BusError; no directory, no security check at all without the option.

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/options.hpp"

namespace twistmocap::bus {
namespace {

namespace fs = std::filesystem;

const char* const kFiles[] = {"identity_ca.cert.pem", "cert.pem", "key.pem", "permissions_ca.cert.pem",
                              "governance.p7s", "permissions.p7s"};

struct Enclave {
  fs::path dir = fs::temp_directory_path() / ("twistmocap_enclave_" + std::to_string(::getpid()) + "_" +
                                              std::to_string(counter()++));
  Enclave() {
    fs::create_directories(dir);
    for (const char* f : kFiles) std::ofstream(dir / f) << "x";
  }
  ~Enclave() { fs::remove_all(dir); }
  static int& counter() {
    static int n = 0;
    return n;
  }
};

BusOptions secure(const fs::path& dir) {
  BusOptions o;
  o.security_dir = dir.string();
  return o;
}

TEST(SecurityOptions, CompleteEnclaveGivesAbsolutePaths) {
  Enclave e;
  EXPECT_NO_THROW(validate(secure(e.dir)));
  const SecurityFiles f = security_files(e.dir.string());
  EXPECT_EQ(f.certificate, (e.dir / "cert.pem").string());
  EXPECT_EQ(f.governance, (e.dir / "governance.p7s").string());
  EXPECT_TRUE(fs::path(f.identity_ca).is_absolute());
  EXPECT_TRUE(f.crl.empty());
  std::ofstream(e.dir / "crl.pem") << "x";
  EXPECT_EQ(security_files(e.dir.string()).crl, (e.dir / "crl.pem").string());
}

TEST(SecurityOptions, EachMissingFileIsNamed) {
  for (const char* missing : kFiles) {
    Enclave e;
    fs::remove(e.dir / missing);
    try {
      validate(secure(e.dir));
      ADD_FAILURE() << "no error without " << missing;
    } catch (const BusError& err) {
      EXPECT_NE(std::string(err.what()).find(missing), std::string::npos) << err.what();
    }
  }
}

TEST(SecurityOptions, NoDirectoryIsAnError) {
  EXPECT_THROW(validate(secure("/nonexistent/enclave")), BusError);
  Enclave e;
  EXPECT_THROW(validate(secure(e.dir / "cert.pem")), BusError);  // a file, not a directory
}

TEST(SecurityOptions, WithoutTheOptionNothingIsChecked) {
  BusOptions o;
  EXPECT_FALSE(o.security_dir);
  EXPECT_NO_THROW(validate(o));
}

}  // namespace
}  // namespace twistmocap::bus
