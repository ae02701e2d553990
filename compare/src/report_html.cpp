// report.html: self-contained (inline CSS, images as base64 PNG data URIs, no network, no
// JavaScript), failures first.
#include <algorithm>
#include <sstream>

#include "reyes/compare/report.h"
#include "reyes/compare/report_files.h"

#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace reyes {

std::string base64_encode(const std::vector<unsigned char>& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = unsigned(in[i]) << 16 | unsigned(in[i + 1]) << 8 | in[i + 2];
    out += t[v >> 18 & 63];
    out += t[v >> 12 & 63];
    out += t[v >> 6 & 63];
    out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = unsigned(in[i]) << 16;
    out += t[v >> 18 & 63];
    out += t[v >> 12 & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = unsigned(in[i]) << 16 | unsigned(in[i + 1]) << 8;
    out += t[v >> 18 & 63];
    out += t[v >> 12 & 63];
    out += t[v >> 6 & 63];
    out += '=';
  }
  return out;
}

std::vector<unsigned char> encode_png(const ReportImage& im) {
  std::vector<unsigned char> bytes;
  if (im.width <= 0 || im.height <= 0 || im.rgb.size() != size_t(im.width) * im.height * 3)
    return bytes;
  stbi_write_png_to_func(
      [](void* ctx, void* data, int size) {
        auto* v = static_cast<std::vector<unsigned char>*>(ctx);
        const unsigned char* p = static_cast<const unsigned char*>(data);
        v->insert(v->end(), p, p + size);
      },
      &bytes, im.width, im.height, 3, im.rgb.data(), im.width * 3);
  return bytes;
}

namespace {

std::string esc(const std::string& s) {
  return html_escape(s);
}

int rank(Verdict v) {  // failures first
  switch (v) {
    case Verdict::kFail:
      return 0;
    case Verdict::kWarn:
      return 1;
    case Verdict::kPass:
      return 2;
    default:
      return 3;
  }
}

const char* kCss = R"(
body{font:14px/1.4 system-ui,-apple-system,"Segoe UI",sans-serif;margin:24px;background:#fafafa;color:#222}
h1{font-size:22px;margin:0 0 4px} h2{font-size:17px;margin:0}
.verdict{display:inline-block;padding:2px 10px;border-radius:10px;font-weight:600;color:#fff;text-transform:uppercase;font-size:12px}
.pass{background:#2e7d32}.warn{background:#ef8f00}.fail{background:#c62828}.skip{background:#777}
.check{background:#fff;border:1px solid #ddd;border-left:6px solid #999;border-radius:4px;margin:14px 0;padding:12px 16px}
.check.c-pass{border-left-color:#2e7d32}.check.c-warn{border-left-color:#ef8f00}.check.c-fail{border-left-color:#c62828}
table{border-collapse:collapse;margin:8px 0} td,th{border:1px solid #ddd;padding:2px 8px;text-align:left;font-size:13px}
th{background:#f0f0f0} td.num{font-family:ui-monospace,monospace}
.images{display:flex;flex-wrap:wrap;gap:12px;margin:8px 0} figure{margin:0} figcaption{font-size:12px;color:#555}
img{image-rendering:pixelated;border:1px solid #ccc;max-width:360px;height:auto;background:#000}
pre{background:#f4f4f4;padding:8px;overflow-x:auto;font-size:12px} code{font-family:ui-monospace,monospace}
.summary-table td{font-size:13px}
)";

}  // namespace

std::string report_to_html(const Report& r) {
  std::vector<const ReportCheck*> order;
  for (const ReportCheck& c : r.checks) order.push_back(&c);
  std::stable_sort(order.begin(), order.end(), [](const ReportCheck* a, const ReportCheck* b) {
    return rank(a->verdict) < rank(b->verdict);
  });
  std::ostringstream h;
  const Verdict v = r.verdict();
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<title>" << esc(r.title) << "</title><style>" << kCss << "</style></head><body>\n";
  h << "<h1>" << esc(r.title) << " <span class=\"verdict " << verdict_label(v) << "\">"
    << verdict_label(v) << "</span></h1>\n";
  h << "<p>Scene <code>" << esc(r.scene) << "</code>. Reproduce: <code>" << esc(r.command)
    << "</code></p>\n";
  h << "<table class=\"summary-table\"><tr><th>check</th><th>verdict</th><th>summary</th></tr>\n";
  for (const ReportCheck* c : order)
    h << "<tr><td>" << esc(c->name) << "</td><td><span class=\"verdict "
      << verdict_label(c->verdict) << "\">" << verdict_label(c->verdict) << "</span></td><td>"
      << esc(c->summary) << "</td></tr>\n";
  h << "</table>\n";
  for (const ReportCheck* c : order) {
    h << "<div class=\"check c-" << verdict_label(c->verdict) << "\"><h2>" << esc(c->name)
      << " <span class=\"verdict " << verdict_label(c->verdict) << "\">"
      << verdict_label(c->verdict) << "</span></h2>\n<p>" << esc(c->summary) << "</p>\n";
    if (!c->metrics.empty()) {
      h << "<table><tr><th>metric</th><th>value</th></tr>\n";
      for (const auto& [k, val] : c->metrics)
        h << "<tr><td>" << esc(k) << "</td><td class=\"num\">" << esc(val) << "</td></tr>\n";
      h << "</table>\n";
    }
    if (!c->images.empty()) {
      h << "<div class=\"images\">\n";
      for (const ReportImage& im : c->images) {
        const std::vector<unsigned char> png = encode_png(im);
        if (png.empty()) continue;
        h << "<figure><img alt=\"" << esc(im.label) << "\" width=\"" << im.width << "\" height=\""
          << im.height << "\" src=\"data:image/png;base64," << base64_encode(png)
          << "\"><figcaption>" << esc(im.label) << "</figcaption></figure>\n";
      }
      h << "</div>\n";
    }
    if (!c->details.empty()) h << "<pre>" << esc(c->details) << "</pre>\n";
    for (const std::string& cmd : c->commands) h << "<p><code>" << esc(cmd) << "</code></p>\n";
    h << "</div>\n";
  }
  h << "</body></html>\n";
  return h.str();
}

}  // namespace reyes
