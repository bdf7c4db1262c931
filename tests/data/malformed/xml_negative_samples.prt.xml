<scene><integrator type="prt"><integer name="PRTSampleCount" value="-5"/><string name="cubemap" value="c"/></integrator><mesh type="obj"><string name="filename" value="m.obj"/></mesh></scene>
