<?xml version="1.0" encoding="UTF-8"?>
<logs xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
<log uidWell="w" uidWellbore="wb" uid="l"><nameWell>CORPUS-1</nameWell><name>depth_log</name>
<indexType>measured depth</indexType><direction>increasing</direction><indexCurve>DEPT</indexCurve>
<nullValue>-999.25</nullValue>
<logCurveInfo uid="DEPT"><mnemonic>DEPT</mnemonic><unit>ft</unit><typeLogData>double</typeLogData></logCurveInfo>
<logCurveInfo uid="WOB"><mnemonic>WOB</mnemonic><unit>klbf</unit><typeLogData>double</typeLogData></logCurveInfo>
<logCurveInfo uid="RPM"><mnemonic>RPM</mnemonic><unit>rpm</unit><typeLogData>double</typeLogData></logCurveInfo>
<logCurveInfo uid="ROP"><mnemonic>ROP</mnemonic><unit>ft/h</unit><typeLogData>double</typeLogData></logCurveInfo>
<logCurveInfo uid="GAS"><mnemonic>GAS</mnemonic><unit>Euc</unit><typeLogData>double</typeLogData></logCurveInfo>
<logData><mnemonicList>DEPT,WOB,RPM,ROP,GAS</mnemonicList><unitList>ft,klbf,rpm,ft/h,Euc</unitList>
<data>5000.0,10.000,60.000,11.210,0.5000</data>
<data>5001.0,16.364,78.750,21.203,0.5000</data>
<data>5002.0,22.727,97.500,27.939,0.5000</data>
<data>5003.0,29.091,116.250,35.986,0.5000</data>
<data>5004.0,14.545,71.250,17.084,0.5000</