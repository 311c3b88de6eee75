// twistmocap security: DDS-Security enclaves (docs/security.md) made with Debian's `openssl`
// run as a child process (no libssl linked). `init` makes one CA (identity and permissions CA
// at once; kept when it exists, so a second run re-issues identities: rotation), a signed
// governance for the domain and one SROS2-style enclave per identity (DIR/<name>/ with
// identity_ca.cert.pem, cert.pem, key.pem, permissions_ca.cert.pem, governance.p7s,
// permissions.p7s); `revoke` lists identities in a CRL that every enclave then carries.

#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "bus_cli_options.hpp"
#include "child_process.hpp"
#include "commands.hpp"

namespace twistmocap::cli {
namespace {

namespace fs = std::filesystem;

/// What a role may do: DDS topic names (fnmatch patterns, as DDS-Security permissions take
/// them). The ROS 2 topics (`rt/…`, also under a namespace) are the fusion's bridge outputs
/// (`fusion --ros2`, `ros2-bridge`) and its optional sensor_msgs/Imu input (`--ros2-imu`).
struct Role {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
};

const std::map<std::string, Role>& roles() {
  static const std::map<std::string, Role> r = {
      {"imu", {{"twistmocap/imu", "twistmocap/imu_hub"}, {}}},
      // It reads its own outputs too: a hot standby follows the latched Calibration, and
      // `ros2-bridge` (same role) reads Skeleton and Calibration.
      {"fusion",
       {{"twistmocap/skeleton", "twistmocap/calibration", "twistmocap/status", "rt/tf", "rt/tf_static",
         "rt/*joint_states", "rt/*robot_description"},
        {"twistmocap/imu", "twistmocap/imu_hub", "twistmocap/command", "twistmocap/calibration",
         "twistmocap/skeleton", "twistmocap/status", "rt/*imu/data"}}},
      {"dashboard", {{}, {"twistmocap/skeleton", "twistmocap/status", "twistmocap/calibration"}}},
      // The web dashboard's sensor table reads the IMU stream and its buttons send commands, so
      // `twistmocap dashboard` and `record` run as operator.
      {"operator",
       {{"twistmocap/command"},
        {"twistmocap/skeleton", "twistmocap/status", "twistmocap/calibration", "twistmocap/imu",
         "twistmocap/imu_hub", "twistmocap/command"}}},
  };
  return r;
}

struct InitOptions {
  std::string dir;
  std::vector<std::string> roles;
  std::vector<std::string> subjects;  ///< NAME=ROLE: more identities with a role's rights
  int days = 365;
  int ca_days = 3650;
  std::string organization = "twistmocap";
  std::string country = "DE";
  std::string domains = "0-230";  // Cyclone 0.10 refuses ids above 230 in these documents
  std::string valid_from;  ///< YYYY-MM-DD (UTC midnight); empty: 10 minutes ago
};

struct RevokeOptions {
  std::string dir;
  std::vector<std::string> names;
  int crl_days = 365;
};

std::string find_openssl() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string d; std::getline(dirs, d, ':');)
    if (!d.empty() && ::access((d + "/openssl").c_str(), X_OK) == 0) return d + "/openssl";
  throw std::runtime_error("openssl not found on PATH (Debian: apt-get install openssl)");
}

/// Runs `openssl args…`; its output goes to `log`, shown when it fails.
void openssl(const std::vector<std::string>& args, const fs::path& log) {
  static const std::string exe = find_openssl();
  std::vector<std::string> argv{exe};
  argv.insert(argv.end(), args.begin(), args.end());
  ChildProcess child(argv, {.output = ChildProcess::Output::File, .output_file = log.string(), .env = {}});
  const auto status = child.wait_for(std::chrono::minutes(2));
  if (status && *status == 0) return;
  if (!status) child.stop();
  std::ifstream f(log);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::string cmd = "openssl";
  for (const auto& a : args) cmd += " " + a;
  throw std::runtime_error(cmd + " failed: " + text);
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

/// UTC time as DDS-Security permissions write it (YYYY-MM-DDTHH:MM:SS) and as `openssl ca`
/// takes it (YYYYMMDDHHMMSSZ).
struct Stamp {
  std::string xml, openssl;
};
Stamp stamp(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char a[32], b[32];
  std::strftime(a, sizeof a, "%Y-%m-%dT%H:%M:%S", &tm);
  std::strftime(b, sizeof b, "%Y%m%d%H%M%SZ", &tm);
  return {a, b};
}

std::time_t parse_date(const std::string& s) {
  std::tm tm{};
  std::istringstream in(s);
  in >> std::get_time(&tm, "%Y-%m-%d");
  if (in.fail() || !in.eof()) throw std::invalid_argument("--valid-from '" + s + "' is not YYYY-MM-DD");
  return timegm(&tm);
}

std::pair<int, int> parse_domains(const std::string& s) {
  const auto dash = s.find('-');
  try {
    const int lo = std::stoi(s.substr(0, dash)), hi = dash == std::string::npos ? lo : std::stoi(s.substr(dash + 1));
    if (lo >= 0 && hi <= 230 && lo <= hi) return {lo, hi};
  } catch (const std::exception&) {
  }
  throw std::invalid_argument("--domains '" + s + "' is not MIN-MAX within 0-230 (the most Cyclone 0.10 accepts here)");
}

bool plain_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (unsigned char c : s)
    if (!(std::isalnum(c) || c == '-' || c == '_' || c == '.')) return false;
  return s.front() != '.';
}

/// The CA's database for `openssl ca` (serials, issued and revoked certificates).
std::string ca_config(const fs::path& ca) {
  return fmt::format(
      "[ ca ]\ndefault_ca = twistmocap_ca\n"
      "[ twistmocap_ca ]\ndir = {}\ndatabase = $dir/index.txt\nnew_certs_dir = $dir/issued\n"
      "serial = $dir/serial\ncrlnumber = $dir/crlnumber\ncertificate = $dir/ca.cert.pem\n"
      "private_key = $dir/ca.key.pem\ndefault_md = sha256\npolicy = policy_any\nunique_subject = no\n"
      "x509_extensions = identity_ext\ncopy_extensions = none\n"
      "[ policy_any ]\ncountryName = optional\norganizationName = optional\ncommonName = supplied\n"
      "[ identity_ext ]\nbasicConstraints = critical, CA:FALSE\n"
      "keyUsage = critical, digitalSignature, keyAgreement\n",
      ca.string());
}

std::string domain_xml(std::pair<int, int> d) {
  return fmt::format("<domains><id_range><min>{}</min><max>{}</max></id_range></domains>", d.first, d.second);
}

/// Both vendors' builtin plugins accept these (measured): every participant authenticated
/// and admitted by its permissions; discovery, liveliness and each message protected, every
/// sample's payload and its metadata (inline QoS: the key hash) encrypted.
std::string governance_xml(std::pair<int, int> d) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n    <domain_rule>\n      " +
         domain_xml(d) +
         "\n      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>\n"
         "      <topic_access_rules>\n        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
         "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "        </topic_rule>\n      </topic_access_rules>\n    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
}

std::string criteria(const char* tag, const std::vector<std::string>& topics) {
  if (topics.empty()) return "";
  std::string s = fmt::format("        <{}>\n          <topics>", tag);
  for (const auto& t : topics) s += "<topic>" + t + "</topic>";
  // The default partition and every named one (scale-out wards, docs/scale-out.md).
  s += "</topics>\n          <partitions><partition></partition><partition>*</partition></partitions>\n";
  return s + fmt::format("        </{}>\n", tag);
}

std::string permissions_xml(const std::string& name, const std::string& subject, const Role& role, const Stamp& from,
                            const Stamp& to, std::pair<int, int> d) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n    <grant name=\"" + name + "\">\n      <subject_name>" + subject +
         "</subject_name>\n      <validity><not_before>" + from.xml + "</not_before><not_after>" + to.xml +
         "</not_after></validity>\n      <allow_rule>\n        " + domain_xml(d) + "\n" +
         criteria("publish", role.publish) + criteria("subscribe", role.subscribe) +
         "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
}

void sign(const fs::path& ca, const fs::path& in, const fs::path& out, const fs::path& log) {
  openssl({"smime", "-sign", "-text", "-in", in.string(), "-out", out.string(), "-signer",
           (ca / "ca.cert.pem").string(), "-inkey", (ca / "ca.key.pem").string()},
          log);
}

/// The CA's current CRL, copied into every enclave under `root` (each verifies its peers with it).
void publish_crl(const fs::path& root, const fs::path& ca, int crl_days, const fs::path& log) {
  openssl({"ca", "-batch", "-config", (ca / "openssl.cnf").string(), "-gencrl", "-crldays",
           std::to_string(crl_days), "-out", (ca / "crl.pem").string()},
          log);
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory() && fs::exists(e.path() / "cert.pem"))
      fs::copy_file(ca / "crl.pem", e.path() / "crl.pem", fs::copy_options::overwrite_existing);
}

int run_init(const InitOptions& o) {
  if (o.days < 1 || o.ca_days < 1) throw std::invalid_argument("--days and --ca-days must be ≥ 1");
  const auto domains = parse_domains(o.domains);
  for (const std::string* s : {&o.organization, &o.country})
    if (!plain_name(*s)) throw std::invalid_argument("'" + *s + "': use letters, digits, - _ . only");
  // Which identities: NAME -> role.
  std::map<std::string, std::string> identities;
  for (const auto& r : o.roles) {
    if (!roles().count(r)) throw std::invalid_argument("unknown role '" + r + "' (imu, fusion, dashboard, operator)");
    identities[r] = r;
  }
  for (const auto& s : o.subjects) {
    const auto eq = s.find('=');
    const std::string name = s.substr(0, eq), role = eq == std::string::npos ? "" : s.substr(eq + 1);
    if (!plain_name(name) || name == "ca" || !roles().count(role))
      throw std::invalid_argument("--subjects '" + s + "' is not NAME=ROLE (NAME: letters, digits, - _ .; ROLE: "
                                  "imu, fusion, dashboard or operator)");
    identities[name] = role;
  }
  if (o.roles.empty() && o.subjects.empty())
    for (const auto& [r, _] : roles()) identities[r] = r;

  const fs::path root = fs::absolute(o.dir);
  const fs::path ca = root / "ca";
  fs::create_directories(ca / "issued");
  ::chmod(ca.c_str(), 0700);  // the CA's private key: keep it off the deployed machines
  const fs::path log = ca / "openssl.log";
  const bool new_ca = !fs::exists(ca / "ca.key.pem");
  const std::time_t now = std::time(nullptr);
  // 10 minutes back: hosts whose clocks run a little behind accept the identities at once.
  const std::time_t from = o.valid_from.empty() ? now - 600 : parse_date(o.valid_from);
  const std::time_t to = from + static_cast<std::time_t>(o.days) * 86400;
  if (new_ca) {
    write_file(ca / "openssl.cnf", ca_config(ca));
    write_file(ca / "index.txt", "");
    write_file(ca / "index.txt.attr", "unique_subject = no\n");
    write_file(ca / "serial", "1000\n");
    write_file(ca / "crlnumber", "1000\n");
    openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", (ca / "ca.key.pem").string()},
            log);
    ::chmod((ca / "ca.key.pem").c_str(), 0600);
    openssl({"req", "-x509", "-new", "-key", (ca / "ca.key.pem").string(), "-subj",
             "/C=" + o.country + "/O=" + o.organization + "/CN=" + o.organization + "_ca", "-days",
             std::to_string(o.ca_days), "-sha256", "-out", (ca / "ca.cert.pem").string()},
            log);
  }
  write_file(root / "governance.xml", governance_xml(domains));
  sign(ca, root / "governance.xml", root / "governance.p7s", log);

  const Stamp from_stamp = stamp(from), to_stamp = stamp(to);
  for (const auto& [name, role] : identities) {
    const fs::path enc = root / name;
    fs::create_directories(enc);
    fs::copy_file(ca / "ca.cert.pem", enc / "identity_ca.cert.pem", fs::copy_options::overwrite_existing);
    fs::copy_file(ca / "ca.cert.pem", enc / "permissions_ca.cert.pem", fs::copy_options::overwrite_existing);
    fs::copy_file(root / "governance.p7s", enc / "governance.p7s", fs::copy_options::overwrite_existing);
    openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", (enc / "key.pem").string()},
            log);
    ::chmod((enc / "key.pem").c_str(), 0600);
    // Subject "/C/O/CN": both vendors match it against "CN=…,O=…,C=…" (RFC 2253 order; DDS-NOTES).
    openssl({"req", "-new", "-key", (enc / "key.pem").string(), "-subj",
             "/C=" + o.country + "/O=" + o.organization + "/CN=" + name, "-out", (enc / "cert.csr").string()},
            log);
    openssl({"ca", "-batch", "-config", (ca / "openssl.cnf").string(), "-preserveDN", "-notext", "-startdate",
             from_stamp.openssl, "-enddate", to_stamp.openssl, "-in", (enc / "cert.csr").string(), "-out",
             (enc / "cert.pem").string()},
            log);
    fs::remove(enc / "cert.csr");
    const std::string subject = "CN=" + name + ",O=" + o.organization + ",C=" + o.country;
    write_file(enc / "permissions.xml",
               permissions_xml(name, subject, roles().at(role), from_stamp, to_stamp, domains));
    sign(ca, enc / "permissions.xml", enc / "permissions.p7s", log);
    fmt::print("{}/ ({}): {}, valid {} .. {} UTC\n", enc.string(), role, subject, from_stamp.xml, to_stamp.xml);
  }
  // Identities revoked earlier stay revoked in the new enclaves too.
  if (fs::exists(ca / "crl.pem")) publish_crl(root, ca, o.days, log);
  fmt::print("twistmocap security: {} CA {}; keep {} off the deployed machines\n", new_ca ? "made" : "kept",
             (ca / "ca.cert.pem").string(), ca.string());
  return 0;
}

int run_revoke(const RevokeOptions& o) {
  const fs::path root = fs::absolute(o.dir), ca = root / "ca";
  if (!fs::exists(ca / "openssl.cnf")) throw std::invalid_argument(o.dir + " holds no CA (run `security init` first)");
  const fs::path log = ca / "openssl.log";
  for (const auto& n : o.names) {
    if (!plain_name(n) || !fs::exists(root / n / "cert.pem"))
      throw std::invalid_argument("no identity '" + n + "' in " + o.dir);
    openssl({"ca", "-batch", "-config", (ca / "openssl.cnf").string(), "-revoke", (root / n / "cert.pem").string()},
            log);
  }
  publish_crl(root, ca, o.crl_days, log);
  fmt::print("twistmocap security: revoked {} identit{}; crl.pem copied into every enclave (restart the "
             "participants so they read it)\n",
             o.names.size(), o.names.size() == 1 ? "y" : "ies");
  return 0;
}

}  // namespace

void register_security(CLI::App& app, int& exit_code) {
  auto* sec = app.add_subcommand("security", "DDS-Security enclaves for --security (docs/security.md)");
  sec->require_subcommand(1);
  auto* init = sec->add_subcommand(
      "init",
      "Make a CA (kept if DIR has one: then this re-issues identities), the signed governance and one enclave "
      "DIR/<name>/ per identity, for --security DIR/<name>");
  auto io = std::make_shared<InitOptions>();
  init->add_option("dir", io->dir, "Directory of the CA and the enclaves")->required();
  init->add_option("--roles", io->roles, "Roles to issue, each as DIR/<role>/ (default, with no --subjects: all)")
      ->delimiter(',')
      ->check(CLI::IsMember({"imu", "fusion", "dashboard", "operator"}));
  init->add_option("--subjects", io->subjects,
                   "More identities NAME=ROLE (e.g. fusion-standby=fusion,imu-bed2=imu), each as DIR/<NAME>/")
      ->delimiter(',');
  init->add_option("--days", io->days, "Validity of the identity certificates and permissions [days]")
      ->capture_default_str();
  init->add_option("--ca-days", io->ca_days, "Validity of a new CA certificate [days]")->capture_default_str();
  init->add_option("--valid-from", io->valid_from, "Start of the validity, YYYY-MM-DD UTC (default: 10 minutes ago)");
  init->add_option("--domains", io->domains, "DDS domain ids the governance and permissions cover, MIN-MAX")
      ->capture_default_str();
  init->add_option("--organization", io->organization, "O= of every certificate subject")->capture_default_str();
  init->add_option("--country", io->country, "C= of every certificate subject")->capture_default_str();
  init->callback([io, &exit_code] { exit_code = guarded("security init", [&] { return run_init(*io); }); });

  auto* revoke = sec->add_subcommand(
      "revoke", "Revoke identities: DIR/ca/crl.pem lists them and every enclave in DIR gets a copy (crl.pem)");
  auto ro = std::make_shared<RevokeOptions>();
  revoke->add_option("dir", ro->dir, "Directory made by `security init`")->required();
  revoke->add_option("names", ro->names, "Identities (enclave names) to revoke")->required();
  revoke->add_option("--crl-days", ro->crl_days, "Days until the CRL must be renewed (re-run revoke or init)")
      ->capture_default_str();
  revoke->callback([ro, &exit_code] { exit_code = guarded("security revoke", [&] { return run_revoke(*ro); }); });
}

}  // namespace twistmocap::cli
