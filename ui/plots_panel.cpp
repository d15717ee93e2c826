#include "cathnav/ui/plots_panel.hpp"

#include <QCheckBox>
#include <QFile>
#include <QFileDialog>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>
#include <QTextStream>
#include <QVBoxLayout>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLineSeries>
#include <QtCharts/QValueAxis>

#include <algorithm>
#include <cmath>

#include "cathnav/model/kinematics.hpp"
#include "cathnav/ui/console.hpp"
#include "cathnav/ui/scene_geometry.hpp"

using namespace QtCharts;

namespace cathnav::ui {

namespace {
constexpr double kRadToDeg = 180.0 / model::kPi;
}

const char* PlotsPanel::curveName(Curve c) {
  switch (c) {
    case DistanceLive: return "distance_live_mm";
    case DistanceNavigator: return "distance_navigator_mm";
    case DeltaD1Actual: return "delta_d1_actual_mm";
    case DeltaD1Desired: return "delta_d1_desired_mm";
    case DeltaTheta2Actual: return "delta_theta2_actual_deg";
    case DeltaTheta2Desired: return "delta_theta2_desired_deg";
    case DeltaTheta3Actual: return "delta_theta3_actual_deg";
    case DeltaTheta3Desired: return "delta_theta3_desired_deg";
    case Theta2: return "theta2_deg";
    case Theta3: return "theta3_deg";
    case kCurveCount: break;
  }
  return "?";
}

PlotsPanel::PlotsPanel(Console& console, QWidget* parent) : QWidget(parent), console_(console) {
  auto* outer = new QVBoxLayout(this);
  auto* bar = new QHBoxLayout;
  auto* pause = new QPushButton(tr("&Pause"));
  pause->setCheckable(true);
  pause->setObjectName(QStringLiteral("plotsPause"));
  connect(pause, &QPushButton::toggled, this, &PlotsPanel::setPaused);
  auto* reset = new QPushButton(tr("Reset &zoom"));
  connect(reset, &QPushButton::clicked, this, &PlotsPanel::resetZoom);
  auto* window = new QSpinBox;
  window->setRange(5, 300);
  window->setValue(static_cast<int>(window_s_));
  window->setSuffix(tr(" s"));
  window->setToolTip(tr("time window of the distance and θ plots"));
  connect(window, qOverload<int>(&QSpinBox::valueChanged), this, &PlotsPanel::setWindowSeconds);
  auto* png = new QPushButton(tr("Export PNG…"));
  png->setObjectName(QStringLiteral("plotsExportPng"));
  auto* csv = new QPushButton(tr("Export CSV…"));
  csv->setObjectName(QStringLiteral("plotsExportCsv"));
  auto* clear_btn = new QPushButton(tr("Clear"));
  connect(clear_btn, &QPushButton::clicked, this, &PlotsPanel::clear);
  bar->addWidget(pause);
  bar->addWidget(reset);
  bar->addWidget(new QLabel(tr("window")));
  bar->addWidget(window);
  bar->addStretch(1);
  bar->addWidget(clear_btn);
  bar->addWidget(png);
  bar->addWidget(csv);
  outer->addLayout(bar);
  connect(png, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Export plots as PNG"), QStringLiteral("cathnav-plots.png"),
                                                      tr("PNG images (*.png)"), nullptr, QFileDialog::DontUseNativeDialog);
    if (!path.isEmpty() && exportPng(path)) emit exported(tr("plots written to %1").arg(path));
  });
  connect(csv, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Export plot data as CSV"), QStringLiteral("cathnav-plots.csv"),
                                                      tr("CSV files (*.csv)"), nullptr, QFileDialog::DontUseNativeDialog);
    if (!path.isEmpty() && exportCsv(path)) emit exported(tr("plot data written to %1").arg(path));
  });

  auto* grid = new QGridLayout;
  plots_.push_back(makePlot(tr("Distance to target |p_d − p_a| (mm) vs t (s)"), {DistanceLive, DistanceNavigator}, false));
  plots_.push_back(makePlot(tr("θ2, θ3 of the estimate (°) vs t (s)"), {Theta2, Theta3}, false));
  plots_.push_back(makePlot(tr("δd1 (mm) per iteration"), {DeltaD1Actual, DeltaD1Desired}, true));
  plots_.push_back(makePlot(tr("δθ2 (°) per iteration"), {DeltaTheta2Actual, DeltaTheta2Desired}, true));
  plots_.push_back(makePlot(tr("δθ3 (°) per iteration"), {DeltaTheta3Actual, DeltaTheta3Desired}, true));
  grid->addWidget(plots_[0].view, 0, 0, 1, 2);
  grid->addWidget(plots_[1].view, 0, 2, 1, 1);
  grid->addWidget(plots_[2].view, 1, 0);
  grid->addWidget(plots_[3].view, 1, 1);
  grid->addWidget(plots_[4].view, 1, 2);
  grid->setRowStretch(0, 3);
  grid->setRowStretch(1, 2);
  outer->addLayout(grid, 1);
}

PlotsPanel::~PlotsPanel() = default;

PlotsPanel::Plot PlotsPanel::makePlot(const QString& title, std::vector<Curve> curves, bool by_iteration) {
  Plot p;
  p.chart = new QChart;
  p.chart->setTitle(title);
  p.chart->setAnimationOptions(QChart::NoAnimation);
  // Units are in the title and the legend sits at the right: the height goes to the curves.
  p.chart->legend()->setAlignment(Qt::AlignRight);
  p.chart->setMargins(QMargins(2, 2, 2, 2));
  p.x = new QValueAxis;
  p.x->setLabelFormat(by_iteration ? QStringLiteral("%d") : QStringLiteral("%.0f"));
  p.y = new QValueAxis;
  // Small labels so that the axes keep their numbers when the plots share the window.
  QFont small = p.chart->font();
  small.setPointSizeF(7.5);
  for (QValueAxis* a : {p.x, p.y}) {
    a->setLabelsFont(small);
    a->setTickCount(4);
  }
  p.y->setLabelFormat(QStringLiteral("%.1f"));
  p.chart->legend()->setFont(small);
  QFont title_font = small;
  title_font.setBold(true);
  title_font.setPointSizeF(8.5);
  p.chart->setTitleFont(title_font);
  p.chart->addAxis(p.x, Qt::AlignBottom);
  p.chart->addAxis(p.y, Qt::AlignLeft);
  static const std::array<const char*, kCurveCount> kLegend{"live", "navigator", "δq_a", "δq_d", "δq_a", "δq_d",
                                                            "δq_a", "δq_d", "θ2",   "θ3"};
  for (Curve c : curves) {
    auto* s = new QLineSeries;
    s->setName(QString::fromUtf8(kLegend[c]));
    s->setUseOpenGL(false);
    p.chart->addSeries(s);
    s->attachAxis(p.x);
    s->attachAxis(p.y);
    series_[c] = s;
  }
  p.curves = std::move(curves);
  p.by_iteration = by_iteration;
  p.view = new QChartView(p.chart);
  p.view->setRenderHint(QPainter::Antialiasing, false);
  p.view->setRubberBand(QChartView::RectangleRubberBand);
  p.view->setMinimumSize(150, 140);  // three across fit under the 3D view
  p.view->setToolTip(tr("drag a rectangle to zoom; Reset zoom to follow the data again"));
  return p;
}

void PlotsPanel::append(Curve c, double x, double y) {
  if (!std::isfinite(y)) return;
  auto& d = data_[c];
  d.emplace_back(x, y);
  const bool by_iteration = c >= DeltaD1Actual && c <= DeltaTheta3Desired;
  if (by_iteration) {
    while (d.size() > max_iterations_) d.pop_front();
  } else {
    // Keep twice the window so that widening it shows history at once.
    while (!d.empty() && d.front().x() < x - 2.0 * window_s_) d.pop_front();
  }
}

void PlotsPanel::onSnapshot(const app::AppSnapshot& s) {
  const double t = console_.elapsed_s();
  const auto& nav = s.control.nav;
  bool changed = false;
  if (s.has_frame && s.frame.frame_number != last_frame_number_) {
    last_frame_number_ = s.frame.frame_number;
    if (const auto d = console_.liveDistance_mm()) {
      append(DistanceLive, t, *d);
      changed = true;
    }
  }
  if (nav.task == control::NavTask::Automatic && nav.distance_mm > 0.0 &&
      (nav.distance_mm != last_navigator_distance_ || data_[DistanceNavigator].empty() ||
       t - data_[DistanceNavigator].back().x() > 0.2)) {
    last_navigator_distance_ = nav.distance_mm;
    append(DistanceNavigator, t, nav.distance_mm);
    changed = true;
  }
  if (nav.estimate_valid) {
    append(Theta2, t, nav.q_a.theta2_rad * kRadToDeg);
    append(Theta3, t, nav.q_a.theta3_rad * kRadToDeg);
    changed = true;
  }
  if (nav.moves_issued != last_moves_issued_) {
    last_moves_issued_ = nav.moves_issued;
    const Eigen::Vector3d q = nav.q_a.asVector();
    if (have_iteration_ && nav.estimate_valid) {
      // δq_a of the previous move = the change of the estimate across it, against its δq_d.
      const Eigen::Vector3d dq_a = q - q_at_last_move_;
      const double it = iteration_++;
      append(DeltaD1Actual, it, dq_a.x());
      append(DeltaD1Desired, it, dq_d_last_.x());
      append(DeltaTheta2Actual, it, dq_a.y() * kRadToDeg);
      append(DeltaTheta2Desired, it, dq_d_last_.y() * kRadToDeg);
      append(DeltaTheta3Actual, it, dq_a.z() * kRadToDeg);
      append(DeltaTheta3Desired, it, dq_d_last_.z() * kRadToDeg);
      changed = true;
    }
    const bool model_move = nav.estimate_valid && !nav.delta_q_d.isZero(0.0);
    have_iteration_ = model_move;
    q_at_last_move_ = q;
    dq_d_last_ = nav.delta_q_d;
  }
  if (changed && !paused_) refresh();
}

void PlotsPanel::refresh() {
  const double t = console_.elapsed_s();
  // A time plot that follows the data shows only the window: handing the chart the history
  // kept beyond it (twice the window) only costs it painting time. A zoomed plot gets all of it,
  // since the operator may be looking at the past.
  const double window_start = std::max(t, window_s_) - window_s_;
  for (const auto& p : plots_) {
    const bool whole = p.by_iteration || p.chart->isZoomed();
    for (Curve c : p.curves) {
      if (!series_[c]) continue;
      const auto& d = data_[c];
      auto first = d.begin();
      if (!whole) {
        first = std::lower_bound(d.begin(), d.end(), window_start, [](const QPointF& q, double x) { return q.x() < x; });
        if (first != d.begin()) --first;  // one point before, so the line enters at the left edge
      }
      series_[c]->replace(QVector<QPointF>(first, d.end()));
    }
  }
  for (auto& p : plots_) {
    if (p.chart->isZoomed()) continue;  // the operator is looking at a detail: leave it alone
    double xmin = 0, xmax = 1, ymin = 0, ymax = 0;
    bool any = false;
    if (p.by_iteration) {
      for (Curve c : p.curves)
        for (const auto& q : data_[c]) {
          xmin = any ? std::min(xmin, q.x()) : q.x();
          xmax = any ? std::max(xmax, q.x()) : q.x();
          ymin = any ? std::min(ymin, q.y()) : q.y();
          ymax = any ? std::max(ymax, q.y()) : q.y();
          any = true;
        }
      if (xmax - xmin < 10) xmax = xmin + 10;
    } else {
      xmax = std::max(t, window_s_);
      xmin = xmax - window_s_;
      for (Curve c : p.curves)
        for (const auto& q : data_[c]) {
          if (q.x() < xmin) continue;
          ymin = any ? std::min(ymin, q.y()) : q.y();
          ymax = any ? std::max(ymax, q.y()) : q.y();
          any = true;
        }
    }
    if (!any) ymin = 0, ymax = 1;
    const double pad = std::max(0.05 * (ymax - ymin), 0.5);
    p.x->setRange(xmin, xmax);
    p.y->setRange(ymin - pad, ymax + pad);
  }
  console_.notifyPlotsRefreshed();
}

void PlotsPanel::setPaused(bool paused) {
  paused_ = paused;
  if (!paused_) refresh();
}

void PlotsPanel::setWindowSeconds(int seconds) {
  window_s_ = std::max(1, seconds);
  if (!paused_) refresh();
}

void PlotsPanel::resetZoom() {
  for (auto& p : plots_) p.chart->zoomReset();
  refresh();
}

void PlotsPanel::clear() {
  for (auto& d : data_) d.clear();
  iteration_ = 0;
  have_iteration_ = false;
  refresh();
}

bool PlotsPanel::exportPng(const QString& path, bool all) {
  const QPixmap pix = all ? grab() : plots_[0].view->grab();
  return pix.save(path, "PNG");
}

bool PlotsPanel::exportCsv(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate | QIODevice::Text)) return false;
  QTextStream out(&f);
  out << "curve,x,y\n";
  for (int c = 0; c < kCurveCount; ++c)
    for (const auto& q : data_[c])
      out << curveName(static_cast<Curve>(c)) << ',' << QString::number(q.x(), 'g', 10) << ','
          << QString::number(q.y(), 'g', 10) << '\n';
  return f.error() == QFile::NoError;
}

}  // namespace cathnav::ui
