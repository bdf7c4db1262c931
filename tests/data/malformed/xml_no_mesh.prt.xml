<scene><integrator type="prt"><string name="cubemap" value="c"/></integrator></scene>
