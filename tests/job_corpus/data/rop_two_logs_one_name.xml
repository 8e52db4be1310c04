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
<data>5004.0,14.545,71.250,17.084,0.5000</data>
<data>5005.0,20.909,90.000,26.782,0.5000</data>
<data>5006.0,27.273,108.750,36.673,0.5000</data>
<data>5007.0,12.727,63.750,14.569,0.5000</data>
<data>5008.0,19.091,82.500,22.801,0.5000</data>
<data>5009.0,25.455,101.250,31.696,0.5000</data>
<data>5010.0,10.909,120.000,17.682,0.5000</data>
<data>5011.0,17.273,75.000,19.795,0.5000</data>
<data>5012.0,23.636,93.750,28.855,0.5000</data>
<data>5013.0,30.000,112.500,41.604,0.5000</data>
<data>5014.0,15.455,67.500,17.740,0.5000</data>
<data>5015.0,21.818,86.250,24.646,0.5000</data>
<data>5016.0,28.182,105.000,37.552,0.5000</data>
<data>5017.0,13.636,60.000,14.481,0.5000</data>
<data>5018.0,20.000,78.750,24.531,0.5000</data>
<data>5019.0,26.364,97.500,35.466,0.5000</data>
<data>5020.0,11.818,116.250,19.782,0.5000</data>
<data>5021.0,18.182,71.250,18.508,0.5000</data>
<data>5022.0,24.545,90.000,30.596,0.5000</data>
<data>5023.0,10.000,108.750,14.948,0.5000</data>
<data>5024.0,16.364,63.750,18.837,0.5000</data>
<data>5025.0,22.727,82.500,25.562,0.5000</data>
<data>5026.0,29.091,101.250,36.060,0.5000</data>
<data>5027.0,14.545,120.000,25.381,0.5000</data>
<data>5028.0,20.909,75.000,21.359,0.5000</data>
<data>5029.0,27.273,93.750,33.064,0.5000</data>
<data>5030.0,12.727,112.500,18.962,0.5000</data>
<data>5031.0,19.091,67.500,19.851,0.5000</data>
<data>5032.0,25.455,86.250,28.543,0.5000</data>
<data>5033.0,10.909,105.000,17.573,0.5000</data>
<data>5034.0,17.273,60.000,17.263,0.5000</data>
<data>5035.0,23.636,78.750,26.988,0.5000</data>
<data>5036.0,30.000,97.500,37.682,0.5000</data>
<data>5037.0,15.455,116.250,21.870,0.5000</data>
<data>5038.0,21.818,71.250,25.144,0.5000</data>
<data>5039.0,28.182,90.000,32.666,0.5000</data>
</logData></log>
<log uidWell="w" uidWellbore="wb" uid="l"><nameWell>CORPUS-1</nameWell><name>depth_log</name>
<indexType>measured depth</indexType><direction>increasing</direction><indexCurve>DEPT</indexCurve>
<nullValue>-999.25</nullValue>
<logCurveInfo uid="DEPT"><mnemonic>DEPT</mnemonic><unit>ft</unit><typeLogData>double</typeLogData></logCurveInfo>
<logCurveInfo uid="WOB"><mnemonic>WOB</mnemonic><unit>klbf</unit><typeLogData>double</typeLogData></logCurveInfo>
<logCurveInfo uid="RPM"><mnemonic>RPM</mnemonic><unit>rpm</unit><typeLogData>double</typeLogData></logCurveInfo>
<logCurveInfo uid="ROP"><mnemonic>ROP</mnemonic><unit>ft/h</unit><typeLogData>double</typeLogData></logCurveInfo>
<logCurveInfo uid="GAS"><mnemonic>GAS</mnemonic><unit>Euc</unit><typeLogData>double</typeLogData></logCurveInfo>
<logData><mnemonicList>DEPT,WOB,RPM,ROP,GAS</mnemonicList><unitList>ft,klbf,rpm,ft/h,Euc</unitList>
<data>5100.0,10.000,60.000,11.210,0.5000</data>
<data>5101.0,16.364,78.750,21.203,0.5000</data>
<data>5102.0,22.727,97.500,27.939,0.5000</data>
<data>5103.0,29.091,116.250,35.986,0.5000</data>
<data>5104.0,14.545,71.250,17.084,0.5000</data>
<data>5105.0,20.909,90.000,26.782,0.5000</data>
<data>5106.0,27.273,108.750,36.673,0.5000</data>
<data>5107.0,12.727,63.750,14.569,0.5000</data>
<data>5108.0,19.091,82.500,22.801,0.5000</data>
<data>5109.0,25.455,101.250,31.696,0.5000</data>
<data>5110.0,10.909,120.000,17.682,0.5000</data>
<data>5111.0,17.273,75.000,19.795,0.5000</data>
<data>5112.0,23.636,93.750,28.855,0.5000</data>
<data>5113.0,30.000,112.500,41.604,0.5000</data>
<data>5114.0,15.455,67.500,17.740,0.5000</data>
<data>5115.0,21.818,86.250,24.646,0.5000</data>
<data>5116.0,28.182,105.000,37.552,0.5000</data>
<data>5117.0,13.636,60.000,14.481,0.5000</data>
<data>5118.0,20.000,78.750,24.531,0.5000</data>
<data>5119.0,26.364,97.500,35.466,0.5000</data>
<data>5120.0,11.818,116.250,19.782,0.5000</data>
<data>5121.0,18.182,71.250,18.508,0.5000</data>
<data>5122.0,24.545,90.000,30.596,0.5000</data>
<data>5123.0,10.000,108.750,14.948,0.5000</data>
<data>5124.0,16.364,63.750,18.837,0.5000</data>
<data>5125.0,22.727,82.500,25.562,0.5000</data>
<data>5126.0,29.091,101.250,36.060,0.5000</data>
<data>5127.0,14.545,120.000,25.381,0.5000</data>
<data>5128.0,20.909,75.000,21.359,0.5000</data>
<data>5129.0,27.273,93.750,33.064,0.5000</data>
<data>5130.0,12.727,112.500,18.962,0.5000</data>
<data>5131.0,19.091,67.500,19.851,0.5000</data>
<data>5132.0,25.455,86.250,28.543,0.5000</data>
<data>5133.0,10.909,105.000,17.573,0.5000</data>
<data>5134.0,17.273,60.000,17.263,0.5000</data>
<data>5135.0,23.636,78.750,26.988,0.5000</data>
<data>5136.0,30.000,97.500,37.682,0.5000</data>
<data>5137.0,15.455,116.250,21.870,0.5000</data>
<data>5138.0,21.818,71.250,25.144,0.5000</data>
<data>5139.0,28.182,90.000,32.666,0.5000</data>
</logData></log>
</logs>
