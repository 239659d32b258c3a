#include "atom_rviz_calibration/common/calibrate_flags.h"

#include <QJsonArray>

#include <algorithm>

namespace atom_rviz_calibration
{
namespace
{
const QStringList kFlagKeys = { "name", "long", "dest", "group", "help", "required", "type", "default", "values" };
const QStringList kValueKeys = { "metavar", "type",    "unit",      "min",         "max",       "min_exclusive",
                                 "max_exclusive", "choices", "suggested", "path_mode", "file_filter", "selects" };
const QStringList kValueTypes = { "int", "float", "choice", "path", "selection", "string" };

QString jsonText(const QJsonValue& v, bool integer)
{
  if (v.isBool())
    return v.toBool() ? QStringLiteral("true") : QStringLiteral("false");
  if (v.isDouble())
    return integer ? QString::number(static_cast<qint64>(v.toDouble())) : QString::number(v.toDouble(), 'g', 12);
  if (v.isString())
    return v.toString();
  return {};
}

QString bound(double x, bool exclusive, bool lower)
{
  return lower ? QStringLiteral("%1%2").arg(exclusive ? "(" : "[").arg(QString::number(x, 'g', 12))
               : QStringLiteral("%1%2").arg(QString::number(x, 'g', 12)).arg(exclusive ? ")" : "]");
}

bool parseValue(const QJsonObject& o, const QString& where, FlagValue* v, QString* error, QStringList* warnings)
{
  for (const QString& key : kValueKeys)
    if (!o.contains(key))
    {
      *error = QStringLiteral("%1: no \"%2\" key").arg(where, key);
      return false;
    }
  v->metavar = o.value("metavar").toString();
  v->type = o.value("type").toString();
  v->unit = o.value("unit").toString();
  v->has_min = o.value("min").isDouble();
  v->has_max = o.value("max").isDouble();
  v->min = o.value("min").toDouble();
  v->max = o.value("max").toDouble();
  v->min_exclusive = o.value("min_exclusive").toBool(false);
  v->max_exclusive = o.value("max_exclusive").toBool(false);
  for (const QJsonValue& c : o.value("choices").toArray())
    v->choices << c.toString();
  v->suggested = o.value("suggested");
  v->path_mode = o.value("path_mode").toString();
  v->file_filter = o.value("file_filter").toString();
  v->selects = o.value("selects").toString();
  if (!kValueTypes.contains(v->type))
  {
    warnings->append(QStringLiteral("%1 has value type \"%2\", which this panel does not know: edited as text")
                         .arg(where, v->type));
    v->type = QStringLiteral("string");
  }
  if (v->type == "choice" && v->choices.isEmpty())
  {
    *error = QStringLiteral("%1: a \"choice\" value with no choices").arg(where);
    return false;
  }
  if (v->type == "selection" && v->selects != "sensors" && v->selects != "collections")
    warnings->append(QStringLiteral("%1 selects \"%2\", which this panel does not know: edited as text")
                         .arg(where, v->selects));
  return true;
}

bool parseFlag(const QJsonObject& o, int index, Flag* f, QString* error, QStringList* warnings)
{
  const QString label = o.value("name").toString().isEmpty() ? QStringLiteral("flag #%1").arg(index + 1)
                                                              : QStringLiteral("flag %1").arg(o.value("name").toString());
  for (const QString& key : kFlagKeys)
    if (!o.contains(key))
    {
      *error = QStringLiteral("%1: no \"%2\" key").arg(label, key);
      return false;
    }
  f->name = o.value("name").toString();
  f->long_name = o.value("long").toString();
  f->dest = o.value("dest").toString();
  f->group = o.value("group").toString();
  f->help = o.value("help").toString();
  f->required = o.value("required").toBool(false);
  f->type = o.value("type").toString();
  f->default_value = o.value("default");
  if (f->name.isEmpty() || f->dest.isEmpty())
  {
    *error = QStringLiteral("%1: \"name\" and \"dest\" must be non-empty strings").arg(label);
    return false;
  }
  if (!o.value("values").isArray())
  {
    *error = QStringLiteral("%1: \"values\" is not a list").arg(label);
    return false;
  }
  const QJsonArray values = o.value("values").toArray();
  for (int i = 0; i < values.size(); ++i)
  {
    FlagValue v;
    if (!values[i].isObject())
    {
      *error = QStringLiteral("%1: value %2 is not an object").arg(label).arg(i + 1);
      return false;
    }
    if (!parseValue(values[i].toObject(), QStringLiteral("%1 value %2").arg(label).arg(i + 1), &v, error, warnings))
      return false;
    f->values.push_back(v);
  }
  return true;
}
}  // namespace

QString Flag::initialText(int i) const
{
  if (i < 0 || i >= values.size())
    return {};
  const bool integer = values[i].type == "int";
  if (!values[i].suggested.isNull() && !values[i].suggested.isUndefined())
    return jsonText(values[i].suggested, integer);
  const QJsonValue d = default_value.isArray() ? default_value.toArray().at(i) : default_value;
  return jsonText(d, integer);
}

QString Flag::syntax() const
{
  QStringList parts;
  for (const FlagValue& v : values)
    parts << (v.metavar.isEmpty() ? v.type.toUpper() : v.metavar);
  return parts.join(QLatin1Char(' '));
}

QString Flag::valueSummary() const
{
  QStringList parts;
  if (!isBool())
  {
    QString d;
    if (default_value.isArray())
    {
      QStringList items;
      for (const QJsonValue& v : default_value.toArray())
        items << jsonText(v, values.value(0).type == "int");
      d = items.join(QLatin1Char(' '));
    }
    else
      d = jsonText(default_value, values.value(0).type == "int");
    if (!d.isEmpty())
      parts << QStringLiteral("default %1").arg(d);
  }
  for (const FlagValue& v : values)
  {
    QString p;
    if (v.has_min || v.has_max)
      p = QStringLiteral("%1 in %2, %3")
              .arg(v.metavar, v.has_min ? bound(v.min, v.min_exclusive, true) : QStringLiteral("(-∞"),
                   v.has_max ? bound(v.max, v.max_exclusive, false) : QStringLiteral("∞)"));
    if (!v.choices.isEmpty())
      p = QStringLiteral("one of %1").arg(v.choices.join(", "));
    if (!v.unit.isEmpty())
      p += (p.isEmpty() ? QStringLiteral("in %1") : QStringLiteral(" %1")).arg(v.unit);
    if (!p.isEmpty())
      parts << p;
  }
  return parts.join("; ");
}

const Flag* FlagSet::find(const QString& dest) const
{
  for (const Flag& f : flags)
    if (f.dest == dest)
      return &f;
  return nullptr;
}

QString FlagSet::groupTitle(const QString& id) const
{
  for (const FlagGroup& g : groups)
    if (g.id == id)
      return g.title.isEmpty() ? id : g.title;
  return id;
}

bool parseFlagSet(const QJsonObject& json, FlagSet* out, QString* error, QStringList* warnings)
{
  *out = FlagSet();
  warnings->clear();
  if (json.value("ok").isBool() && !json.value("ok").toBool())
  {
    *error = json.value("error").toString(QStringLiteral("no reason given"));
    return false;
  }
  for (const char* key : { "program", "format", "groups", "flags" })
    if (!json.contains(key))
    {
      *error = QStringLiteral("no \"%1\" key in the flag description").arg(key);
      return false;
    }
  out->program = json.value("program").toString();
  out->format = json.value("format").toInt(0);
  if (out->format != 1)
  {
    *error = QStringLiteral("flag description format %1; this panel reads format 1").arg(json.value("format").toVariant().toString());
    return false;
  }
  for (const QJsonValue& g : json.value("groups").toArray())
    out->groups.push_back({ g.toObject().value("id").toString(), g.toObject().value("title").toString() });
  const QJsonArray flags = json.value("flags").toArray();
  if (flags.isEmpty())
  {
    *error = QStringLiteral("the flag description lists no flags");
    return false;
  }
  QVector<Flag> listed;
  for (int i = 0; i < flags.size(); ++i)
  {
    Flag f;
    if (!flags[i].isObject())
    {
      *error = QStringLiteral("flag #%1 is not an object").arg(i + 1);
      return false;
    }
    if (!parseFlag(flags[i].toObject(), i, &f, error, warnings))
      return false;
    for (const Flag& other : listed)
      if (other.dest == f.dest)
      {
        *error = QStringLiteral("flags %1 and %2 have the same dest \"%3\"").arg(other.name, f.name, f.dest);
        return false;
      }
    listed.push_back(f);
  }
  auto rank = [out](const Flag& f) {
    for (int g = 0; g < out->groups.size(); ++g)
      if (out->groups[g].id == f.group)
        return g;
    return static_cast<int>(out->groups.size());
  };
  std::stable_sort(listed.begin(), listed.end(), [&](const Flag& a, const Flag& b) { return rank(a) < rank(b); });
  out->flags = listed;
  return true;
}

QStringList buildCalibrateArguments(const FlagSet& flags, const FlagStates& states, const QString& results_file)
{
  QStringList args;
  for (const Flag& f : flags.flags)
  {
    if (f.dest == kResultsFileDest)
      continue;
    const FlagState s = states.value(f.dest);
    if (!f.required && !s.on)
      continue;
    QStringList values;
    for (int i = 0; i < f.values.size(); ++i)
      values << s.values.value(i).trimmed();
    if (values.contains(QString()))
      continue;  // a value not typed yet: leave the flag out rather than pass a dangling one
    args << f.name << values;
  }
  const Flag* rf = flags.find(kResultsFileDest);
  if (rf && !results_file.isEmpty())
    args << rf->name << results_file;
  return args;
}

QStringList missingRequiredFlags(const FlagSet& flags, const FlagStates& states)
{
  QStringList missing;
  for (const Flag& f : flags.flags)
  {
    if (!f.required || f.dest == kResultsFileDest)
      continue;
    const FlagState s = states.value(f.dest);
    for (int i = 0; i < f.values.size(); ++i)
      if (s.values.value(i).trimmed().isEmpty())
      {
        missing << f.name;
        break;
      }
  }
  return missing;
}

}  // namespace atom_rviz_calibration
