// report.html of a sweep: self-contained (inline CSS and JavaScript, the data and every image
// embedded, no network). The script draws one time-vs-error plot per metric as SVG, log axes,
// one series per backend, the Pareto front joined and filled; hovering or clicking a point (or
// a table row) shows its thumbnail and error heatmap beside the plots.
#include <string>

#include "reyes/compare/report.h"
#include "reyes/compare/report_files.h"
#include "reyes/compare/sweep_report.h"

namespace reyes {

namespace {

const char* kSweepCss = R"(
body{font:14px/1.4 system-ui,-apple-system,"Segoe UI",sans-serif;margin:24px;background:#fafafa;color:#222}
h1{font-size:22px;margin:0 0 4px} h2{font-size:17px;margin:18px 0 6px}
code{font-family:ui-monospace,monospace;font-size:12px}
.layout{display:flex;gap:18px;align-items:flex-start}
.plots{display:flex;flex-wrap:wrap;gap:10px;flex:1}
.plot{background:#fff;border:1px solid #ddd;border-radius:4px}
.plot text{font-size:11px;fill:#333} .plot .title{font-size:13px;font-weight:600}
.plot .grid{stroke:#eee} .plot .axis{stroke:#888}
.pt{cursor:pointer;stroke-width:1.5} .pt.sel{stroke:#000;stroke-width:3}
.front{fill:none;stroke-width:1.5;stroke-dasharray:4 2}
#panel{position:sticky;top:10px;width:380px;background:#fff;border:1px solid #ddd;border-radius:4px;padding:10px}
#panel img{image-rendering:pixelated;border:1px solid #ccc;width:172px;height:auto;background:#000}
#panel .imgs{display:flex;gap:8px} figure{margin:0} figcaption{font-size:11px;color:#555}
table{border-collapse:collapse;margin:8px 0;font-size:12px} td,th{border:1px solid #ddd;padding:2px 6px;text-align:right}
th{background:#f0f0f0} td.l{text-align:left} tr.sel td{background:#fff4c2} tr.row{cursor:pointer}
.failed td,.missing td{color:#c62828} .not_applicable td{color:#777}
.legend span{display:inline-block;margin-right:14px} .sw{display:inline-block;width:10px;height:10px;border-radius:5px;margin-right:4px}
)";

const char* kSweepScript = R"JS(
(function(){
const data = JSON.parse(document.getElementById('sweep-data').textContent);
const points = data.report.points, metrics = data.report.metrics;
const colors = {cpu:'#1f77b4', gpu:'#d62728'};
const NS = 'http://www.w3.org/2000/svg';
function el(name, attrs, parent){const e=document.createElementNS(NS,name);for(const k in attrs)e.setAttribute(k,attrs[k]);if(parent)parent.appendChild(e);return e;}
function value(p, key){
  if(p.status!=='ok') return NaN;
  const e=p.error; if(key==='dssim') return 1-e.ssim;
  if(key==='psnr') return e.psnr===null?Infinity:e.psnr;
  return e[key];
}
function fmt(v){if(!isFinite(v))return v>0?'+inf':(v<0?'-inf':'n/a');if(v===0)return '0';const a=Math.abs(v);return (a>=1e4||a<1e-3)?v.toExponential(3):v.toPrecision(4);}
function tick(v){if(v>=1&&v<1e6)return String(Math.round(v*1e6)/1e6);return v.toExponential(0);}
function range(vals, log){
  let lo=Infinity, hi=-Infinity;
  for(const v of vals){ if(!isFinite(v)) continue; if(log&&v<=0) continue; lo=Math.min(lo,v); hi=Math.max(hi,v); }
  if(!isFinite(lo)){lo=log?1e-3:0; hi=log?1:1;}
  if(log){ lo=Math.pow(10,Math.floor(Math.log10(lo))); hi=Math.pow(10,Math.ceil(Math.log10(hi))); if(hi<=lo) hi=lo*10; }
  else { const pad=(hi-lo)*0.08||1; lo-=pad; hi+=pad; }
  return [lo,hi];
}
function scale(lo,hi,log,a,b){ return v=>{ if(log){ v=Math.max(v,lo); return a+(Math.log10(v)-Math.log10(lo))/(Math.log10(hi)-Math.log10(lo))*(b-a);} return a+(v-lo)/(hi-lo)*(b-a);}; }
const W=380,H=280,L=58,R=12,T=24,B=40;
const ok = points.map((p,i)=>i).filter(i=>points[i].status==='ok');
const selectFns=[];
function select(i){ for(const f of selectFns) f(i); }
const plots=document.getElementById('plots');
for(const m of metrics){
  const svg=el('svg',{id:'plot-'+m.key,class:'plot',width:W,height:H,viewBox:'0 0 '+W+' '+H},plots);
  const xs=ok.map(i=>points[i].median_ms), ys=ok.map(i=>value(points[i],m.key));
  const [x0,x1]=range(xs,true), [y0,y1]=range(ys,m.log_axis);
  const sx=scale(x0,x1,true,L,W-R), sy=scale(y0,y1,m.log_axis,H-B,T);
  el('text',{x:L,y:15,class:'title'},svg).textContent=m.label+(m.lower_is_better?' (lower is better)':' (higher is better)');
  for(let d=Math.log10(x0); d<=Math.log10(x1)+1e-9; d+=1){const v=Math.pow(10,d),x=sx(v);
    el('line',{x1:x,x2:x,y1:T,y2:H-B,class:'grid'},svg); el('text',{x:x,y:H-B+14,'text-anchor':'middle'},svg).textContent=tick(v);}
  const yt=[]; if(m.log_axis){for(let d=Math.log10(y0); d<=Math.log10(y1)+1e-9; d+=1) yt.push(Math.pow(10,d));} else {for(let k=0;k<=4;k++) yt.push(y0+(y1-y0)*k/4);}
  for(const v of yt){const y=sy(v); el('line',{x1:L,x2:W-R,y1:y,y2:y,class:'grid'},svg); el('text',{x:L-4,y:y+4,'text-anchor':'end'},svg).textContent=m.log_axis?tick(v):fmt(v);}
  el('line',{x1:L,x2:W-R,y1:H-B,y2:H-B,class:'axis'},svg); el('line',{x1:L,x2:L,y1:T,y2:H-B,class:'axis'},svg);
  el('text',{x:(L+W-R)/2,y:H-6,'text-anchor':'middle'},svg).textContent='frame time (ms, median, log)';
  const fronts=data.report.fronts[m.key]||{};
  for(const b in fronts){ const idx=fronts[b]; if(idx.length<2) continue;
    const pts=idx.map(i=>{let v=value(points[i],m.key); if(!isFinite(v)) v=v>0?y1:y0; return sx(points[i].median_ms)+','+sy(v);}).join(' ');
    el('polyline',{points:pts,class:'front',stroke:colors[b]||'#555'},svg); }
  const circles={};
  for(const i of ok){ const p=points[i]; let v=value(p,m.key); const clipped=!isFinite(v)||(m.log_axis&&v<=0);
    if(clipped) v=(v>0)?y1:y0;
    const front=p.pareto&&p.pareto[m.key]; const c=colors[p.backend]||'#555';
    const circle=el('circle',{class:'pt','data-point':i,cx:sx(p.median_ms),cy:sy(v),r:front?5.5:4,fill:front?c:'#fff',stroke:c},svg);
    el('title',{},circle).textContent=p.label+'\n'+m.label+' '+fmt(value(p,m.key))+(clipped?' (drawn at the axis edge)':'')+'\n'+fmt(p.median_ms)+' ms'+(front?'\nPareto front':'');
    circle.addEventListener('mouseenter',()=>select(i)); circle.addEventListener('click',()=>select(i));
    circles[i]=circle; }
  selectFns.push(i=>{for(const k in circles) circles[k].classList.toggle('sel',+k===i);});
}
const tbody=document.getElementById('rows'); const rows={};
points.forEach((p,i)=>{ const tr=document.createElement('tr'); tr.className='row '+p.status; rows[i]=tr;
  const cells=[i,p.label,p.status,p.status==='ok'?fmt(p.median_ms):'',p.status==='ok'?p.micropolygons:'',p.status==='ok'?p.samples_tested:'',p.status==='ok'?fmt(p.peak_rss_bytes/1048576):''];
  for(const m of metrics) cells.push(p.status==='ok'?fmt(value(p,m.key))+(p.pareto[m.key]?' *':''):'');
  cells.push(p.status==='ok'?p.error.see_through_pixels:''); cells.push(p.message||'');
  cells.forEach((c,k)=>{const td=document.createElement('td'); td.textContent=c; if(k===1||k===2||k===cells.length-1) td.className='l'; tr.appendChild(td);});
  tr.addEventListener('click',()=>select(i)); tbody.appendChild(tr); });
selectFns.push(i=>{for(const k in rows) rows[k].classList.toggle('sel',+k===i);});
const panel=document.getElementById('panel');
selectFns.push(i=>{ const p=points[i]; const im=data.images[p.key]||{};
  let h='<b>'+p.label.replace(/&/g,'&amp;').replace(/</g,'&lt;')+'</b><br>status '+p.status;
  if(p.status==='ok'){ h+='<br>'+fmt(p.median_ms)+' ms median of '+p.frame_ms.length+', '+p.micropolygons+' micropolygons, '+p.samples_tested+' samples tested, peak '+fmt(p.peak_rss_bytes/1048576)+' MiB';
    h+='<br>'+metrics.map(m=>m.label+' '+fmt(value(p,m.key))).join(', ')+', see-through pixels '+p.error.see_through_pixels; }
  else h+='<br>'+(p.message||'').replace(/&/g,'&amp;').replace(/</g,'&lt;');
  h+='<div class="imgs">';
  if(im.thumbnail) h+='<figure><img alt="thumbnail" src="'+im.thumbnail+'"><figcaption>image</figcaption></figure>';
  if(im.heatmap) h+='<figure><img alt="error heatmap" src="'+im.heatmap+'"><figcaption>error (black 0, pale yellow &ge; '+data.report.heatmap_scale+')</figcaption></figure>';
  h+='</div>'; panel.innerHTML=h; });
if(ok.length) select(ok[0]);
})();
)JS";

// JSON inside <script>: "</" must not appear (it would close the element).
std::string script_safe(std::string json) {
  for (size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 2))
    json.replace(at, 2, "<\\/");
  return json;
}

}  // namespace

std::string sweep_report_html(const nlohmann::json& report, const SweepImages& images) {
  nlohmann::json data;
  data["report"] = report;
  data["images"] = nlohmann::json::object();
  for (const auto& [key, pngs] : images)
    for (const auto& [name, bytes] : pngs)
      if (!bytes.empty())
        data["images"][key][name] = "data:image/png;base64," + base64_encode(bytes);
  const nlohmann::json& plan = report.at("plan");
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>reyes sweep: ";
  h += html_escape(plan.value("scene", "")) + "</title><style>" + kSweepCss +
       "</style></head><body>\n";
  h += "<h1>Speed/accuracy sweep</h1>\n<p>Scene <code>" + html_escape(plan.value("scene", "")) +
       "</code>, " + std::to_string(plan.value("frames", 0)) +
       " timed frames a point (median). Reference: " + html_escape(report.value("reference", "")) +
       ". Reproduce: <code>" + html_escape(report.value("command", "")) + "</code></p>\n";
  h += "<p class=\"legend\"><span><i class=\"sw\" style=\"background:#1f77b4\"></i>cpu</span>"
       "<span><i class=\"sw\" style=\"background:#d62728\"></i>gpu</span>"
       "<span>filled and joined: Pareto front (no other point of that backend is both faster "
       "and more accurate)</span><span>points at an axis edge: 0 error or infinite "
       "PSNR</span></p>\n";
  h += "<div class=\"layout\"><div id=\"plots\" class=\"plots\"></div><div id=\"panel\">"
       "Hover or click a point.</div></div>\n";
  h += "<h2>Points</h2>\n<table><thead><tr><th>#</th><th>point</th><th>status</th><th>ms</th>"
       "<th>micropolygons</th><th>samples tested</th><th>peak MiB</th>";
  for (const SweepMetric& m : sweep_metrics()) h += "<th>" + html_escape(m.label) + "</th>";
  h += "<th>see-through px</th><th>message</th></tr></thead><tbody id=\"rows\"></tbody></table>\n";
  h += "<p>* on the Pareto front of that metric. Machine-readable: report.json, points.csv.</p>\n";
  h += "<script type=\"application/json\" id=\"sweep-data\">" + script_safe(data.dump()) +
       "</script>\n";
  h += std::string("<script>") + kSweepScript + "</script>\n</body></html>\n";
  return h;
}

}  // namespace reyes
