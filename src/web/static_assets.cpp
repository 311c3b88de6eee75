#include "twistmocap/web/static_assets.hpp"

namespace twistmocap::web {

HttpResponse serve_asset(const HttpRequest& request, std::span<const StaticAsset> assets) {
  HttpResponse r;
  if (request.method != "GET" && request.method != "HEAD") {
    r.status = 405;
    r.body = "method not allowed\n";
    return r;
  }
  if (request.path == "/healthz") {
    r.status = 200;
    r.body = "ok\n";
    return r;
  }
  const std::string_view path = request.path == "/" ? std::string_view("/index.html") : std::string_view(request.path);
  for (const StaticAsset& a : assets) {
    if (a.path != path) continue;
    r.status = 200;
    r.content_type = std::string(a.content_type);
    if (request.method == "GET") r.body = std::string(a.body);
    // Health data: the page may talk to this server only, and nobody may frame it.
    r.headers = {{"Content-Security-Policy",
                  "default-src 'self'; connect-src 'self' ws: wss:; img-src 'self' data: blob:; "
                  "style-src 'self' 'unsafe-inline'; frame-ancestors 'none'"},
                 {"X-Content-Type-Options", "nosniff"},
                 {"Referrer-Policy", "no-referrer"},
                 {"Cache-Control", "no-store"}};
    return r;
  }
  r.status = 404;
  r.body = assets.empty() ? "this twistmocap was built without the dashboard app (TWISTMOCAP_DASHBOARD_APP=OFF)\n"
                          : "not found\n";
  return r;
}

}  // namespace twistmocap::web
