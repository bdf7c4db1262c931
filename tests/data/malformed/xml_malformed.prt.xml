<scene>
<integrator type="prt">
<string name="type" value="shadowed"
</scene>
