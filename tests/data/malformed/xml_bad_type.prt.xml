<scene><integrator type="prt"><string name="type" value="glossy"/><string name="cubemap" value="c"/></integrator><mesh type="obj"><string name="filename" value="m.obj"/></mesh></scene>
