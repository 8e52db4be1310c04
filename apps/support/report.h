#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "support/plot.h"

namespace derrick::app {

/// Builds report.md, the short human summary of a job that links its plots (DESIGN.md §6).
///
///   ReportBuilder report;
///   report.Heading(1, "simulate: stick_slip_adrc")
///       .Paragraph("ADRC keeps the bit speed within 5 % of the reference after 8 s.")
///       .KeyValue({{"ISE", FormatNumber(ise, 4)}, {"job file", job_file}})
///       .Table({"controller", "ISE", "IAE"}, {{"PI", "0.12", "0.8"}, {"ADRC", "0.03", "0.2"}})
///       .Image("bit speed against reference", out.Plot(spec, "bit_speed"));
///   WriteTextFileAtomically(out.PathFor("report.md"), report.str());
///
/// Blocks are separated by one blank line. Text passed to Heading and Paragraph is Markdown and is
/// written as is (so `code` and *emphasis* work). Table cells are escaped so that a '|' or a line
/// break cannot break the table; key-value items are kept on one line. Image paths must be
/// relative to report.md (the outputs are moved together on commit, absolute paths would dangle);
/// spaces and parentheses in them are percent-encoded.
class ReportBuilder final {
 public:
  /// `level` 1–6 ("#" to "######"); std::invalid_argument otherwise. Line breaks become spaces.
  ReportBuilder& Heading(int level, std::string_view text);
  /// One paragraph of Markdown.
  ReportBuilder& Paragraph(std::string_view text);
  /// A GitHub-flavoured Markdown table. Every row must have headers.size() cells, and there must be
  /// at least one header; std::invalid_argument otherwise.
  ReportBuilder& Table(const std::vector<std::string>& headers,
                       const std::vector<std::vector<std::string>>& rows);
  /// `![alt](relative_file)`. std::invalid_argument if `relative_file` is empty or absolute.
  ReportBuilder& Image(std::string_view alt, std::string_view relative_file);
  /// Links the image of a figure written by OutputDirectory::Plot (`plot.image()`: the PNG, else
  /// the SVG). Adds nothing when no image was written (--plots none), so the report never links
  /// a file that does not exist.
  ReportBuilder& Image(std::string_view alt, const PlotFiles& plot);
  /// A bullet list "- **key**: value", in the given order.
  ReportBuilder& KeyValue(const std::vector<std::pair<std::string, std::string>>& items);

  /// The document so far, ending in a newline (empty if nothing was added).
  std::string str() const { return text_; }

 private:
  void BeginBlock();

  std::string text_;
};

}  // namespace derrick::app
